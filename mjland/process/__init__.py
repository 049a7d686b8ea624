"""The mjland process's lifetime: signals as clean ends, and children that die with it."""
