"""A small ros2cli stand-in: the verbs this project's users type, nothing more."""
