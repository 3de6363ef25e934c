"""Planning along the task's straight path (the path LPs)."""
