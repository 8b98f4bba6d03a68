"""The record of a run: the SQLite recorder and ``result.json`` writer, the run folder, and the reader."""
