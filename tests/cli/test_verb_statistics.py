"""The computations behind `ros2 topic bw|delay` and `ros2 param dump`, on known inputs."""

import pytest
import yaml
from pushlearn_cli.verbs.param import dump_yaml, nest_parameters, python_value
from pushlearn_cli.verbs.topic_bw import BandwidthStatistics, format_bandwidth
from pushlearn_cli.verbs.topic_delay import NO_NEW_MESSAGES, DelayStatistics, format_delay
from rcl_interfaces.msg import ParameterType, ParameterValue

S = 1_000_000_000  # ns


def test_bandwidth_over_the_window_until_now():
    stats = BandwidthStatistics(window_size=3)
    assert stats.bandwidth(10 * S) is None
    stats.add(1 * S, 100)
    assert stats.bandwidth(10 * S) is None  # one message: no rate yet
    for t, size in ((2 * S, 200), (3 * S, 300), (4 * S, 400)):
        stats.add(t, size)
    # the window keeps 200, 300, 400 B; from the oldest (2 s) to now (6 s): 900 B / 4 s
    assert stats.bandwidth(6 * S) == pytest.approx((225.0, 3, 300.0, 200, 400))
    assert stats.bandwidth(2 * S) is None  # clock reset: the window is cleared
    assert stats.bandwidth(10 * S) is None
    with pytest.raises(ValueError):
        BandwidthStatistics(0)


def test_bandwidth_lines_in_ros2cli_units():
    assert format_bandwidth((225.0, 3, 300.0, 200, 400)) == (
        "225 B/s from 3 messages\n\tMessage size mean: 300 B min: 200 B max: 400 B")
    assert format_bandwidth((38_530.0, 100, 385.0, 380, 390)) == (
        "38.53 KB/s from 100 messages\n\tMessage size mean: 0.39 KB min: 0.38 KB max: 0.39 KB")
    assert format_bandwidth((2_500_000.0, 10, 250_000.0, 1_000, 500_000)).startswith(
        "2.50 MB/s from 10 messages\n\tMessage size mean: 0.25 MB min: 0.00 MB max: 0.50 MB")


def test_delay_statistics_and_report():
    stats = DelayStatistics(window_size=2)
    stats.add(10 * S, 9 * S)  # the first message only starts the window
    assert stats.report() is None
    stats.add(11 * S, 10 * S)  # 1 s
    stats.add(12 * S, 9 * S)  # 3 s
    report = stats.report()
    assert report == pytest.approx((2.0, 1.0, 3.0, 1.0, 2))
    assert format_delay(report) == (
        "average delay: 2.000\n\tmin: 1.000s max: 3.000s std dev: 1.00000s window: 2")
    assert stats.report() == NO_NEW_MESSAGES and format_delay(NO_NEW_MESSAGES) == NO_NEW_MESSAGES
    stats.add(13 * S, 13 * S)  # window of 2: the 1 s delay drops out
    assert stats.report() == pytest.approx((1.5, 0.0, 3.0, 1.5, 2))
    assert stats.add(0, 0) is True and stats.report() is None  # time reset
    stats.add(5 * S, 5 * S)  # before the first arrival: the window restarts
    assert stats.report() is None


def test_param_dump_yaml_nests_dotted_names():
    values = [ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.5),
              ParameterValue(type=ParameterType.PARAMETER_INTEGER_ARRAY,
                             integer_array_value=[1, 2]),
              ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="x"),
              ParameterValue(type=ParameterType.PARAMETER_NOT_SET)]
    names = ["gains.a", "gains.list", "name", "unset"]
    assert python_value(values[1]) == [1, 2] and python_value(values[3]) is None
    assert nest_parameters(names, [1, 2, 3, 4]) == {"gains": {"a": 1, "list": 2}, "name": 3,
                                                    "unset": 4}
    text = dump_yaml("/ns/node", names, values)
    assert text == ("/ns/node:\n  ros__parameters:\n    gains:\n      a: 0.5\n      list:\n"
                    "      - 1\n      - 2\n    name: x\n    unset: null\n")
    assert yaml.safe_load(text)["/ns/node"]["ros__parameters"]["gains"]["list"] == [1, 2]
