"""The simulator node's console script, ended quietly by Ctrl-C."""
from push_perception.quiet_entry import entry

sim = entry('push_sim.sim_node')
