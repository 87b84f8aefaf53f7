"""pybullet worlds and robot models, built from parameters. DIRECT mode only, deterministic."""
