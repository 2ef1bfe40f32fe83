"""Unattended runs: plan files, the plan runner, its output folder and the command line."""
