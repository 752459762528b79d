"""Receding-horizon simulation: form -> solve (hot started) -> advance the state -> log."""
