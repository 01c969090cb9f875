# The outcome of one PushCommand (driver -> all, /push/result). Exactly one per command.

uint8 EXECUTED=0              # the push was carried out
uint8 REJECTED=1              # the command was refused before anything moved (see reason)
uint8 FAILED=2                # execution started but did not complete (see reason)

std_msgs/Header header        # stamp: when the result was published; frame_id: "table"
uint64 id                     # PushCommand.id this result answers
uint32 goal_id                # PushCommand.goal_id, echoed
builtin_interfaces/Time command_stamp  # PushCommand.header.stamp, echoed
bool world_reset              # the world was reset after the command was stamped (it is then REJECTED)
uint8 status                  # EXECUTED, REJECTED or FAILED
string reason                 # human-readable cause when status != EXECUTED; empty otherwise
geometry_msgs/Point start     # the segment as executed (m, frame `table`), copied from the command
geometry_msgs/Point end
builtin_interfaces/Time mask_stamp  # stamp of the first /push/mask taken after the push settled
float64 duration              # wall time the execution took (s)
