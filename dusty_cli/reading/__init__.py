"""Stage 1, reading files: YAML events, bounded reads, atomic writes, JSON text."""
