"""Stage 6, text: rich tables, maps, progress and JSON, rendered from the run layer's reports."""
