"""Benchmarks behind `mjland bench {sim,vision,control} --json`."""
