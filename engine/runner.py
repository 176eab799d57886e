"""Drives a Simulation through a scene's run: sampling, progress, checkpoints, output."""

import dataclasses
import logging
import platform
import resource
import sys
import time

import numpy as np

from . import SOURCE_HASH, checkpoint, io, provenance
from .displacement import DisplacementTracker
from .flow_field import FlowFieldSampler
from .simulation import Simulation

log = logging.getLogger("engine")

PROGRESS_LOG_SECONDS = 30.0  # period of progress lines when not on a terminal


def fingerprint_but_steps(scene):
    """The scene's fingerprint with run.steps left out: a checkpoint whose scene differs only
    in its length can be continued, which extends the run."""
    return dataclasses.replace(scene, run=dataclasses.replace(scene.run, steps=0)).fingerprint()


def make_simulation(scene, device="cpu", track_particles=False):
    """The scene's Simulation on the CPU (the default) or the GPU (`engine.gpu`)."""
    if device == "gpu":
        from .gpu import GpuSimulation

        return GpuSimulation(scene, track_particles=track_particles)
    if device != "cpu":
        raise ValueError(f"device = {device!r}: must be 'cpu' or 'gpu'")
    return Simulation(scene, track_particles=track_particles)


class Runner:
    def __init__(self, scene, threads=1, device="cpu"):
        self.scene = scene
        self.threads = threads
        self.device = device
        # following particles needs their numbers carried along the cell sorts
        self.sim = make_simulation(scene, device, track_particles=scene.run.records("displacement"))
        self.samples = {name: [] for name in io.recorded_samples(scene)}
        self.groups = io.recorded_groups(scene)  # what a sample records
        self.records_fluid = "fluid" in self.groups
        self.displacements = DisplacementTracker(self.sim) if "displacement" in self.groups else None
        flow = scene.run.flow_field
        self.flow_field = FlowFieldSampler(flow) if flow is not None else None
        # the state at t = 0, the run file's first sample (a resumed run builds the same one:
        # the initial state follows from the scene and its seed)
        self.initial = self._initial_sample()
        self.stop_requested = None  # a signal number: the run stops after the current step
        self.cost = {}  # what the last call of run() cost (cost_record)

    def _state_values(self):
        """The values of a sample read off the current state, the same at t = 0 as later:
        the bodies, the kinetic temperature, the shear wave, the displacement (all but the
        fluid group, whose temperature and profile come from the sample's step)."""
        sim, groups = self.sim, self.groups
        values = {}
        if "bodies" in groups:
            values |= sim.bodies.sample()
        if "kinetic_temperature" in groups:
            values["kinetic_temperature"] = sim.kinetic_temperature()
        if "shear_wave" in groups:
            values["shear_wave_amplitude"] = sim.shear_wave_amplitude()
        if self.displacements is not None:
            values["mean_square_displacement"] = self.displacements.mean_square()
        return values

    def _initial_sample(self):
        initial = {"time": 0.0}
        if self.records_fluid:
            initial |= {"temperature": np.nan, "momentum": self.sim.momentum(),
                        # a mean over the interval before t = 0: there is none
                        "velocity_profile": np.full((self.scene.box[1], 3), np.nan)}
        return initial | self._state_values()

    def _take_sample(self):
        sim = self.sim
        values = {"time": sim.time}
        if self.records_fluid:
            values |= {"temperature": sim.temperature(), "momentum": sim.momentum(),
                       "velocity_profile": sim.take_velocity_profile()}
        for name, value in (values | self._state_values()).items():
            self.samples[name].append(value)

    def run(self, progress=True, checkpoint_every=0, checkpoint_path=None):
        run = self.scene.run
        sim = self.sim
        bar = None
        if progress and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=run.steps, initial=sim.step, unit="step", file=sys.stderr)
        t_start = time.perf_counter()
        cpu_start = time.process_time()
        step_start = sim.step
        last_log = t_start
        first_step = True
        self.cost = {"resumed_at_step": sim.step, "first_step_s": 0.0}
        while sim.step < run.steps and self.stop_requested is None:
            sample = (sim.step + 1) % run.sample_every == 0
            # the step measures the fluid's observables only where a sample records them
            sim.do_step(sample=sample and self.records_fluid)
            if first_step:
                first_step = False
                sim.synchronize()
                # the first step compiles the kernels (or loads them from numba's cache): it is
                # reported apart and left out of the speed
                first = time.perf_counter() - t_start
                self.cost["first_step_s"] = first
                if progress and first > 2.0:
                    log.info("first step: %.1f s (compiling the engine's kernels on first use after "
                             "an engine change; later runs load them from the cache)", first)
                t_start = time.perf_counter()
                cpu_start = time.process_time()
                step_start = sim.step
                last_log = t_start
            if self.displacements is not None:  # every step, before a sample reads it
                self.displacements.after_step(sim)
            if sample:
                self._take_sample()
            if self.flow_field is not None:
                self.flow_field.after_step(sim)
            if checkpoint_every and sim.step % checkpoint_every == 0 and sim.step < run.steps:
                self.save_checkpoint(checkpoint_path)
            if bar is not None:
                bar.update(1)
            elif progress and time.perf_counter() - last_log > PROGRESS_LOG_SECONDS:
                last_log = time.perf_counter()
                rate = (sim.step - step_start) / (last_log - t_start)
                log.info("step %d / %d (%.0f %%), %.1f steps/s, %.1f ns per particle-step",
                         sim.step, run.steps, 100.0 * sim.step / run.steps, rate,
                         1e9 / (rate * sim.n_particles))
        if bar is not None:
            bar.close()
        sim.synchronize()
        elapsed = time.perf_counter() - t_start
        done = sim.step - step_start
        self.cost |= {"steps_timed": done, "wall_s": elapsed, "cpu_s": time.process_time() - cpu_start,
                      "ns_per_particle_step": 1e9 * elapsed / (done * sim.n_particles) if done else None,
                      "threads": self.threads, "device": self.device, "particles": int(sim.n_particles)}
        if done and progress:
            log.info("%d steps in %.1f s: %.1f ns per particle-step with %d threads",
                     done, elapsed, 1e9 * elapsed / (done * sim.n_particles), self.threads)

    def cost_record(self):
        """What this process's run cost, as `python -m engine run --cost` writes it: the first
        step (compiling or loading the kernels) apart, then the timed steps' wall and CPU
        seconds and wall ns per particle-step, the process's peak memory and the engine's
        arrays (Simulation.memory_bytes, MiB), with the scene's labels, the machine and the
        engine that ran. A resumed run's record covers its last attempt (resumed_at_step)."""
        # ru_maxrss is in KiB on Linux (bytes on macOS, where this reads 1024 times too high)
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        return {"scene_sha256": self.scene.fingerprint(), "labels": dict(self.scene.labels),
                "steps": self.scene.run.steps, **self.cost,
                "max_rss_mb": peak_mb, "engine_array_mb": self.sim.memory_bytes() / 2**20,
                "host": platform.node(), "engine_version": provenance.engine_version(),
                "engine_source_hash": SOURCE_HASH}

    def sample_arrays(self):
        """The samples taken so far, one per sampling interval (t > 0), as arrays."""
        return {name: np.asarray(values) for name, values in self.samples.items()}

    def run_arrays(self):
        """What the run file holds: the initial state at t = 0, then the interval samples."""
        return {name: np.asarray([self.initial[name], *values]) for name, values in self.samples.items()}

    def save_checkpoint(self, path):
        arrays = dict(self.sim.state_arrays())
        for name, values in self.samples.items():
            arrays["sample_" + name] = np.asarray(values)
        if self.flow_field is not None:
            arrays |= self.flow_field.state_arrays()
        if self.displacements is not None:
            arrays |= self.displacements.state_arrays()
        meta = {"scene_fingerprint": self.scene.fingerprint(), "step": self.sim.step,
                "scene_fingerprint_but_steps": fingerprint_but_steps(self.scene),
                "engine_version": provenance.engine_version(), "engine_source_hash": SOURCE_HASH,
                "device": self.device}
        checkpoint.save_checkpoint(path, arrays, meta)

    def restore(self, arrays, meta):
        self.sim.restore({k: v for k, v in arrays.items() if not k.startswith(("sample_", "flow_", "displacement_"))})
        if self.flow_field is not None:
            self.flow_field.restore(arrays)
        if self.displacements is not None:
            self.displacements.restore(arrays)
        for name in self.samples:
            stored = arrays["sample_" + name]
            self.samples[name] = list(stored) if stored.size else []

    def write(self, path):
        flow_blocks = self.flow_field.blocks() if self.flow_field is not None else None
        io.write_run(path, self.scene, self.run_arrays(), flow_field=flow_blocks,
                     engine_version=provenance.engine_version(),
                     git_revision=provenance.git_revision(), source_hash=SOURCE_HASH,
                     extra_attrs={"fluid_particles": int(self.sim.n_particles),
                                  **({"device": self.device} if self.device != "cpu" else {})})
