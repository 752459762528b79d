"""Reference math of MPC (manual Part I ch. 3): condensing, triple integrators, (block)
Kronecker products."""
