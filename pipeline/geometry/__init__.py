"""Geometry of the tasks in their own frame, independent of the arm that executes them."""
