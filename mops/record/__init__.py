"""The record of a run: the SQLite recorder, the typed result (``results``) and its writer, the run folder,
the pure reader, and the re-evaluation of a recorded design (``replay``)."""
