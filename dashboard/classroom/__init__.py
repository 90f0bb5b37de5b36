"""The classroom: who may control (presenter key, guard), how many may connect, private sandboxes on a fair
solver queue, and the shared state file. See docs/classroom.md."""
