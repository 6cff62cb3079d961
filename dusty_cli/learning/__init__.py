"""Stage 3, learning: the training loop, its kernels, the trainer, the exact solver and the policy."""
