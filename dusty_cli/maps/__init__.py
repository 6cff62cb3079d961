"""Stage 1b, real maps: robot-vacuum and SLAM maps read into rooms, doors and shapes (the maps extra)."""
