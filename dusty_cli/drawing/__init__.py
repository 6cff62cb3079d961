"""Stage 6, drawing: SVG, DOT, PNG and charts, written from the run layer's reports."""
