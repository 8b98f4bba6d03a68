"""The engine: a step's problem built from a loaded run file, its evaluation (parallel, interruptible) and its solve."""
