"""Components that controller specs name: the stance state machine and preview horizon of
walking, foot geometry, the swing foot trajectory."""
