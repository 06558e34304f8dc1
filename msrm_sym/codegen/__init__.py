"""Code generation: the symbolic Functions as documented, deterministic C (docs/design.md §1,
§6)."""

from .generator import GENERATED_DIR, generate
from .manifest import load_manifest, source_hash

__all__ = ["GENERATED_DIR", "generate", "load_manifest", "source_hash"]
