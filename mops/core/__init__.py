"""The problem's primitives: tunables, model cases, criterion scaling, batching and the analysis declaration.

Imports only :mod:`mops.errors` and :mod:`mops.registry` from the engine; everything above builds on it.
"""
