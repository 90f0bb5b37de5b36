"""Manufacturing profile errors drawn from the tolerance (K-chart), combined over the hunting cycle (Section 3)."""
