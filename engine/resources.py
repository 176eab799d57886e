"""What a run will need before it starts: memory, disk space, a writable output folder.

The estimates are upper bounds from the scene alone (no particle is created): the command
line compares them with what the machine has and refuses a run that cannot finish, naming
the figures, instead of failing after hours or with a numpy allocation traceback.
"""

import math
import os
import shutil
import tempfile

# Bytes per fluid particle the running engine holds: two buffers of six float64 components
# (2 x 48 B), the 4-byte cell each particle flies into, and the per-cell arrays shared out per
# particle (measured 98.8-130 B by `python -m engine bench`,
# the small sweep slit being the largest); a margin for the setup's temporaries.
BYTES_PER_PARTICLE = 160
# run.record: displacement: the particle's number in the state and its sorting buffer (2 x 8),
# its last position and summed displacement (2 x 3 x 8)
TRACKING_BYTES_PER_PARTICLE = 64
BYTES_PER_CELL = 64
# a netCDF file's fixed part (attributes, the scene's YAML, headers), generously
FILE_OVERHEAD_BYTES = 1 << 20
GIB = float(1 << 30)


def particles_upper_bound(scene):
    """Fluid particles of the scene: density times the box volume (bodies only remove some)."""
    return int(math.ceil(scene.fluid.density * scene.box[0] * scene.box[1] * scene.box[2]))


def memory_bytes(scene):
    """Memory the run holds at most, in bytes."""
    cells = (scene.box[0] + 1) * (scene.box[1] + 1) * (scene.box[2] + 1)
    per_particle = BYTES_PER_PARTICLE + TRACKING_BYTES_PER_PARTICLE * scene.run.records("displacement")
    return particles_upper_bound(scene) * per_particle + cells * BYTES_PER_CELL


def _bytes_per_sample(scene):
    time = 8
    fluid = 8 * (1 + 3 + 4 * scene.box[1])  # temperature, momentum, velocity profile
    bodies = 8 * 16 * len(scene.bodies)  # position, orientation, velocity, angular velocity, quaternion
    run = scene.run
    scalars = 8 * (run.records("kinetic_temperature") + run.records("shear_wave"))
    displacement = 8 * 3 * run.records("displacement")
    return time + fluid * run.records("fluid") + bodies * run.records("bodies") + scalars + displacement


def output_bytes(scene):
    """Size of the run's netCDF file, at most."""
    return FILE_OVERHEAD_BYTES + (scene.run.steps // scene.run.sample_every) * _bytes_per_sample(scene)


def checkpoint_bytes(scene):
    """Size of one checkpoint, at most: every particle row, the samples so far, the bodies."""
    return FILE_OVERHEAD_BYTES + 48 * particles_upper_bound(scene) + output_bytes(scene)


def available_memory_bytes():
    """MemAvailable of /proc/meminfo (Linux), else the physical memory; None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(scene):
    """Raise ValueError if the scene needs more memory than the machine has available."""
    need = memory_bytes(scene)
    have = available_memory_bytes()
    if have is not None and need > have:
        raise ValueError(f"this scene needs about {need / GIB:.1f} GiB of memory "
                         f"({particles_upper_bound(scene):.3g} particles in a {scene.box[0]} x {scene.box[1]} x "
                         f"{scene.box[2]} box), the machine has {have / GIB:.1f} GiB available")


def check_writable(directory, what):
    """Raise ValueError unless a file can be created (and removed) in `directory`."""
    try:
        fd, probe = tempfile.mkstemp(dir=directory, prefix=".write-test-")
        os.close(fd)
        os.remove(probe)
    except OSError as err:
        raise ValueError(f"{what}: cannot write in {directory}: {err.strerror or err}") from None


def check_disk(directory, need, what):
    """Raise ValueError if `directory`'s file system has less than `need` bytes free."""
    free = shutil.disk_usage(directory).free
    if need > free:
        raise ValueError(f"{what}: the run writes up to {need / 1e6:.1f} MB in {directory}, "
                         f"which has {free / 1e6:.1f} MB free")
