"""Learned models of the hybrid 2-stage pushing method, their training, and the planner nodes."""
