# Complete state of the simulated world at one control frame.
# header.stamp = simulated time; header.frame_id = "world".
std_msgs/Header header
# Control-frame counter within the current run (restarts at 0 on reset).
uint64 frame
# Run id, incremented by every reset.
uint32 run
ModelState[] models
Contact[] contacts
