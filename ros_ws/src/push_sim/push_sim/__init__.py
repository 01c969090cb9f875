"""push_sim: PyBullet simulator of the pushing table, its object library and driver node."""
