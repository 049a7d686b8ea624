"""koopman package."""
