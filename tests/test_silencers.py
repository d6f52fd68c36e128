"""The silencers drop only what they name; here TensorBoard's writer-thread traceback."""

import os
import subprocess
import sys
import textwrap

import pytest

# A full disk under TensorBoard's writer thread, with or without the silencer; a process of its
# own, as pytest hooks thread exceptions itself.
SCRIPT = textwrap.dedent(
    """
    import contextlib, errno, sys, time
    from tensorboard.compat.proto import event_pb2
    from tensorboard.summary.writer import record_writer
    from tensorboard.summary.writer.event_file_writer import EventFileWriter
    from perlin_rl.silencers import tensorboard_thread_errors_deferred

    def full_disk(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    record_writer.RecordWriter.write = full_disk
    deferred = sys.argv[2] == "deferred"
    with tensorboard_thread_errors_deferred() if deferred else contextlib.nullcontext():
        for _ in range(200):
            try:
                writer = EventFileWriter(sys.argv[1])  # it writes (and flushes) a first event
                writer.add_event(event_pb2.Event(wall_time=time.time()))
                writer.flush()
            except OSError as error:
                print("raised", error.errno)
                break
            time.sleep(0.01)
    """
)


@pytest.mark.parametrize("mode", ["plain", "deferred"])
def test_a_full_disk_in_the_writer_thread_fails_the_run_without_a_traceback(tmp_path, mode):
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path), mode],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "raised 28"  # the writing thread gets the error either way
    # Plain, the writer thread's error reaches threading's hook ("Exception in thread ...",
    # its traceback may be cut short as the process exits); deferred, nothing is printed.
    printed = "Exception in thread" in done.stderr or "Traceback" in done.stderr
    assert printed is (mode == "plain")
