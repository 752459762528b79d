"""Simulation logs: MCAP files with JSON channels (schemas from the message models)."""
