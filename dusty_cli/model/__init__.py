"""Stage 2, the model: the validated Apartment, its rewards, settings, layout and generators."""
