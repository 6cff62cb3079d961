"""dusty: calibrate the Dusty3000 vacuum robot with tabular Q-learning."""

__version__ = "0.1.0"
