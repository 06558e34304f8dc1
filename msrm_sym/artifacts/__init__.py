"""Build and cache: generated C entries and the libraries compiled from them.

The floor between code generation (``codegen/``) and loading (``runtime/``). An entry of the
artifact cache is generated C with its manifest, keyed on what generated it (the sources of
the symbolic model, controllers and printers, as whole folders, plus the run options); a
library is compiled from an entry and keyed on the entry's rendered C text plus the compiler
and its flags (:func:`~msrm_sym.artifacts.build.library_key`). Every entry is recorded with
the hashes of its files and checked against them before use (cache.py).
"""
