"""Transition logs of a run: BehaviorTree.CPP's FileLogger2 (.btlog, for Groot2) and SQLite (SqliteLogger's tables, and the blackboard's changes)."""
