"""Robot models built from the reference math (manual Part II ch. 1, Part III)."""
