"""The parts of a dashboard Session, each built on a viser GUI API: controls, plots, status, exports.

A panel builds its widgets, reports user actions through the callbacks it is given, and draws what the session
hands it. It holds no session state of its own beyond its widgets. (The 3D view is dashboard/scene3d.py.)
"""
