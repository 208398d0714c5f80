# Progress of a recorder in the loop (pushlearn_bag recorder, parameter progress:=true),
# published on `recorder_progress` after each message of its frame topic (world_state) has
# been written to the bag. A lock-step sim_node with wait_for_recorder:=true does not step
# past a frame before the recorder has reported it.
std_msgs/Header header
# (run, frame) of the newest message of the frame topic written to the bag.
uint32 run
uint64 frame
# Messages written to the bag so far (all topics).
uint64 messages
# Frame-topic messages known to be missing: frames skipped within a run (gaps in the frame
# counter) plus samples the middleware reported lost.
uint64 missing
