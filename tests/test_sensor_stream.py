"""SensorStream alone with a Context: the reading sampled every period from t = 0 and held,
with its time stamp; and the station's stream at its rate."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_polish.systems.ft_sensor import ForceTorqueSensorConfig, SensorStream
from drake_polish.systems.timing import ProfiledLeafSystem


class _Ramp(ProfiledLeafSystem):
    """wrench = [t, 2t, 0, 0, 0, -t], a continuous function of time."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("y", 6, lambda c, o: o.SetFromVector(
            np.array([1.0, 2.0, 0.0, 0.0, 0.0, -1.0]) * c.get_time()))


def _run(period, read_times):
    builder = DiagramBuilder()
    ramp = builder.AddSystem(_Ramp())
    stream = builder.AddSystem(SensorStream(period))
    builder.Connect(ramp.get_output_port(), stream.GetInputPort("wrench"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = stream.GetMyContextFromRoot(simulator.get_context())
    wrench, stamps = [], []
    for t in read_times:
        simulator.AdvanceTo(t)
        wrench.append(stream.GetOutputPort("wrench").Eval(context).copy())
        stamps.append(stream.GetOutputPort("wrench_stamp").Eval(context)[0])
    return np.array(wrench), np.array(stamps)


def test_the_stream_holds_each_sample_for_its_period_and_stamps_it():
    # read between sample times: the held sample is the last one at or before t
    times = 0.0005 + 0.0025 * np.arange(40)
    wrench, stamps = _run(0.01, times)
    for t, w, s in zip(times, wrench, stamps):
        assert s == pytest.approx(0.01 * np.floor(t / 0.01), abs=1e-12)
        assert w == pytest.approx(np.array([1.0, 2.0, 0.0, 0.0, 0.0, -1.0]) * s, abs=1e-12)
    # 100 Hz held: four plant steps of 2.5 ms see one sample
    assert len(set(np.round(stamps, 9))) == 10


def test_the_stream_rate_is_a_sensor_key_off_by_default():
    assert ForceTorqueSensorConfig().stream_rate_hz == 0.0
    with pytest.raises(Exception, match="stream_rate_hz"):
        ForceTorqueSensorConfig(stream_rate_hz=-1.0).validate()


def test_the_station_streams_the_noisy_reading_at_its_rate():
    from drake_polish.station import MakePolishingStation, StationConfig
    config = StationConfig()
    config.sensor.stream_rate_hz = 100.0
    config.sensor.force_noise_std = 0.05
    config.sensor.noise_sample_period = 0.01
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    station.GetInputPort("qdot_command").FixValue(context, np.zeros(7))
    simulator = Simulator(station, context)
    seen, stamps = [], []
    for k in range(200):
        simulator.AdvanceTo(0.001 + k * 0.0025)   # between the sample times
        seen.append(station.GetOutputPort("wrench").Eval(context).copy())
        stamps.append(station.GetOutputPort("wrench_stamp").Eval(context)[0])
    seen, stamps = np.array(seen), np.array(stamps)
    # constant between samples, new at each 10 ms
    changes = np.flatnonzero(np.any(np.diff(seen, axis=0) != 0, axis=1))
    assert np.allclose(np.diff(stamps[changes + 1]), 0.01)
    assert len(changes) == pytest.approx(0.5 / 0.01, abs=1)
    # one noise draw per streamed sample, at the stated std per 10 ms sample (free air)
    held = seen[changes + 1, 2]
    assert np.std(np.diff(held)) / np.sqrt(2) == pytest.approx(0.05, rel=0.25)
