"""sim.pacing: when a paced SITL (`sim --pace-companion`, the UDP demo) stops
sim time for a companion that fell behind, and when it lets a silent one go;
sim.clock_file: the clock both sides then share."""

import random
import threading

import pytest

from sim import clock_file
from sim.pacing import CompanionPacer

IN_COMMAND = True


def test_a_companion_one_setpoint_late_is_waited_for_until_its_setpoint_comes():
    # Given a companion in command whose last setpoint came at t = 10.00 s
    pacer = CompanionPacer(wait_after_s=0.06, give_up_wall_s=1.0)
    # When sim time reaches 10.05 s: on time, no wait
    assert not pacer.must_wait(10.05, 10.0, IN_COMMAND, wall=0.0)
    # When it reaches 10.07 s with no new setpoint: the SITL waits, over wall time
    assert pacer.must_wait(10.07, 10.0, IN_COMMAND, wall=0.01)
    assert pacer.must_wait(10.07, 10.0, IN_COMMAND, wall=0.30)
    # Then the setpoint arrives (stamped 10.07) and time runs again; one wait of 0.3 s counted
    assert not pacer.must_wait(10.07, 10.07, IN_COMMAND, wall=0.31)
    assert pacer.waits == 1
    assert pacer.waited_wall_s == pytest.approx(0.30)


def test_no_wait_while_the_companion_is_not_in_command_or_has_never_streamed():
    pacer = CompanionPacer(wait_after_s=0.06)
    assert not pacer.must_wait(50.0, 10.0, in_command=False, wall=0.0)   # landed, in Hold, disarmed...
    assert not pacer.must_wait(50.0, None, IN_COMMAND, wall=0.0)
    assert pacer.waits == 0


def test_a_companion_silent_for_the_give_up_time_is_let_go_and_a_new_stream_is_waited_for_again():
    # Given a companion silent since t = 10 s (killed, or frozen)
    pacer = CompanionPacer(wait_after_s=0.06, give_up_wall_s=1.0)
    assert pacer.must_wait(10.1, 10.0, IN_COMMAND, wall=0.0)
    # When a second of wall time has gone by: the sim runs on (the failsafe must see it)
    assert pacer.must_wait(10.1, 10.0, IN_COMMAND, wall=0.9)
    assert not pacer.must_wait(10.1, 10.0, IN_COMMAND, wall=1.1)
    assert not pacer.must_wait(12.0, 10.0, IN_COMMAND, wall=1.2)
    assert pacer.given_up == 1
    # Then a restarted stream that falls behind is waited for again
    assert not pacer.must_wait(20.0, 19.98, IN_COMMAND, wall=5.0)
    assert pacer.must_wait(20.1, 19.98, IN_COMMAND, wall=5.1)
    assert pacer.waits == 2


@pytest.mark.parametrize("awake, floor_hz", [(0.2, 19.9), (0.02, 19.2)])
def test_a_starved_companion_keeps_its_stream_rate_in_sim_time(awake, floor_hz):
    # Given a 20 Hz companion scheduled like companion.core.node (drift-free deadlines) that gets
    # the CPU on only one loop pass in five (or in fifty), and a 250 Hz world paced for it
    step, period = 0.004, 0.05
    pacer = CompanionPacer.for_stream(20.0)
    rng = random.Random(7)
    sim, wall, last, deadline, sent = 0.0, 0.0, None, 0.0, 0
    # When 60 s of sim time go by with the companion in command
    while sim < 60.0:
        wall += 0.0005
        if rng.random() < awake and sim >= deadline:          # the companion runs: its setpoint is due
            late = sim - deadline > period
            deadline = sim + period if late else deadline + period
            last, sent = sim, sent + 1
        if not pacer.must_wait(sim, last, IN_COMMAND, wall):
            sim = round(sim + step, 9)
    # Then it streamed at (nearly) 20 Hz of sim time, never gave up, and the SITL waited for it
    assert floor_hz <= sent / 60.0 <= 20.0

    assert pacer.given_up == 0
    assert pacer.waits > 100


def test_pacing_needs_a_stream_rate():
    assert CompanionPacer.for_stream(20.0).wait_after_s == pytest.approx(0.05001)
    with pytest.raises(ValueError, match="setpoint rate must be > 0 Hz"):
        CompanionPacer.for_stream(0.0)


def test_the_clock_file_carries_epoch_and_sim_time_from_the_sitl_to_the_companion(tmp_path):
    # Given a clock file made with an epoch, and the SITL publishing into it
    path = tmp_path / "sim.clock"
    clock_file.create(path, epoch_us=1_700_000_000_000_000)
    publisher = clock_file.ClockPublisher(path)
    companion_clock = clock_file.SimClock(path, speed=8.0)
    assert publisher.epoch_s == 1_700_000_000.0
    assert companion_clock() == 1_700_000_000.0
    # When the SITL publishes sim time 12.345678 s
    publisher.publish(12.345678)
    # Then the companion reads the epoch plus that, in whole microseconds
    assert companion_clock() == pytest.approx(1_700_000_012.345678, abs=1e-6)
    assert companion_clock.sim_s() == 12.345678
    assert companion_clock.speed == 8.0


def test_the_companion_never_reads_a_half_written_time(tmp_path):
    path = tmp_path / "sim.clock"
    clock_file.create(path, epoch_us=0)
    publisher, reader = clock_file.ClockPublisher(path), clock_file.SimClock(path, 1.0)
    done = threading.Event()

    def publish():
        for k in range(1, 20001):
            publisher.publish(k * 0.004)
        done.set()

    writer = threading.Thread(target=publish)
    writer.start()
    seen = []
    while not done.is_set():
        seen.append(reader.sim_s())
    writer.join()
    assert all(round(t / 0.004, 6).is_integer() for t in seen)      # every value one the SITL wrote
    assert seen == sorted(seen)


def test_a_file_that_is_not_a_clock_file_is_refused_naming_it(tmp_path):
    path = tmp_path / "other.bin"
    path.write_bytes(b"not a clock")
    with pytest.raises(ValueError, match="other.bin: not a SITL clock file"):
        clock_file.SimClock(path, 1.0)


def test_a_companion_clock_runs_on_once_the_sitl_is_gone(tmp_path):
    # Given the companion's clock on a SITL's clock file, at 8x, over a fake wall clock
    path = tmp_path / "sim.clock"
    clock_file.create(path, epoch_us=0)
    publisher = clock_file.ClockPublisher(path)
    wall = [100.0]
    clock = clock_file.SimClock(path, speed=8.0, wall=lambda: wall[0])
    wall[0] = 110.0                           # a SITL still starting, however slowly, is not gone
    assert clock() == 0.0
    publisher.publish(50.0)
    assert clock() == 50.0
    # When the SITL publishes nothing for a second (it may be waiting for us): time stands still
    wall[0] = 111.0
    assert clock() == 50.0
    # Then, once it has been silent for longer than it ever waits, the clock runs on at 8x
    wall[0] = 112.5
    assert clock() == pytest.approx(50.0 + 8.0 * 1.0)
    # And a SITL that comes back behind that time never makes it run backwards
    publisher.publish(52.0)
    assert clock() == pytest.approx(58.0)
    publisher.publish(60.0)
    assert clock() == 60.0
