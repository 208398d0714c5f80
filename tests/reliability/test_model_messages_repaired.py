"""A recorder that gets nothing for a while (a process starved on the loaded host, stopped here
with SIGSTOP) records every command and prediction of the model node once it runs again: the
samples the middleware dropped meanwhile (its receive buffers full) are repaired from the
model's publishers, which keep as many as the simulator's world-state publisher (1,000).

They kept 100: across the test hosts of reproduce.sh --hosts a recorder missed 1-4 commands
and predictions in 2 of 4 loaded runs (each lost sample overwritten by exactly the 100th
published after it, before the next heartbeat let the recorder ask for it again); here,
400 frames published while the recorder is stopped, some of them were missing.
"""

import os
import signal

from conftest import installed_executable
from pushlearn_bag.metadata import SEQUENCE_ACCOUNTING_PREFIX
from pushlearn_bag.reader import UnfinishedBagError, bag_info, read_messages

pytest_plugins = ("node_fixtures",)

RUN_FRAMES = 400  # frames published while the recorder is stopped: > 100, < 1,000
TOPICS = ("/world_state", "/prediction", "/actuator_command")
TIMEOUT = 60.0  # s; generous for the loaded 2-core host


def _recorded(bag, topic) -> list:
    """The messages of ``topic`` in the chunks the running recorder has written so far."""
    try:
        return list(read_messages(bag, [topic], allow_unfinished=True))
    except (OSError, UnfinishedBagError, ValueError):
        return []  # nothing readable yet


def test_a_recorder_stopped_during_a_run_records_every_command_and_prediction(
        client, sim, start_model, start_process, tmp_path):
    start_model("model:=gating")
    client.wait_model_ready()
    client.destroy_command_publisher()  # the model is the one command publisher: counted
    bag = tmp_path / "stopped"
    recorder = start_process([installed_executable("pushlearn_bag", "recorder"), *TOPICS,
                              "-o", str(bag)], name="recorder")
    for topic in TOPICS[1:]:
        assert recorder.wait_for_output(f"Subscribed to topic '{topic}' (sequence",
                                        timeout=TIMEOUT), recorder.output()
    client.wait(lambda: all(client.node.count_subscribers(topic) >= 2 for topic in TOPICS),
                TIMEOUT, "the recorder matched on every topic")

    os.kill(recorder.proc.pid, signal.SIGSTOP)
    try:
        first = client.drive(RUN_FRAMES)
    finally:
        os.kill(recorder.proc.pid, signal.SIGCONT)
    # A later run: a reliable reader delivers in order, so once its last prediction is in
    # the bag every one before it was either repaired or given up by the writer.
    end = client.drive(3) + 2
    run = client.worlds[-1].run
    client.wait(lambda: any((m.message.run, m.message.frame) == (run, end + 1)
                            for m in _recorded(bag, "/prediction")),
                TIMEOUT, "the later run's last prediction in the bag")
    recorder.proc.send_signal(signal.SIGTERM)
    assert recorder.proc.wait(timeout=TIMEOUT) == 0, recorder.output()

    custom = bag_info(bag).custom_data
    missing = {topic: custom[f"{SEQUENCE_ACCOUNTING_PREFIX}{topic}"] for topic in TOPICS[1:]}
    predicted = {m.message.frame for m in read_messages(bag, ["/prediction"])
                 if m.message.run == run}
    print(f"messages missing: {missing}; predictions of the stopped run's frames recorded: "
          f"{len([f for f in predicted if first < f <= first + RUN_FRAMES])}")
    assert missing == {"/prediction": "0", "/actuator_command": "0"}, recorder.output()
    assert set(range(first + 1, first + RUN_FRAMES + 1)) <= predicted
