"""The GARTEUR RCAM transport, extended for approach and landing (reference: docs/models/rcam.md)."""
