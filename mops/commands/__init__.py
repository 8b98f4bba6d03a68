"""The commands above the engine: run, report, assess, regress, worst, explore, robust and bench."""
