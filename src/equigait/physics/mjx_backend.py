"""The MJX backend: the same horse, gaits and metrics as `rollout.BatchSimulator`, stepped by MuJoCo's
JAX port (`mujoco-mjx`) so a whole generation (thousands of candidates) runs at once on an accelerator.

Long (over 400 lines) because the device program is one unit: the scan step, the perturbation
forces computed inside it, the chunking that keeps a candidate's bits batch-invariant and the
host-side metrics share their shapes and compile cache.

`MjxSimulator.run(gaits, kp, kv)` has `BatchSimulator.run`'s signature and returns the same
`BatchResult`. It holds a C `BatchSimulator` of the same model and config (one thread) and takes
from it everything that is not stepping: the model, the stand keyframe state, the schedule, the
control table (`control_table.batch_targets`), the perturbation timing and, above all, the metrics
(`compute_metrics`), so every metric is computed by the same code on arrays of the same layout.
Only the stepping differs: `mujoco.mjx.put_model` of that model, `jax.vmap` over candidates (each
candidate's spring-damper gains are its own batched `actuator_gainprm`/`actuator_biasprm`), and
`jax.lax.scan` over the steps, recording the sensordata rows and the qvel and time columns of the
state rows that `compute_metrics` reads.

What MJX lacks, and what this backend does instead (MJX 3.17 with MuJoCo 4.0.1; `mjx_model.py`):
- Contact sensors with `reduce="netforce"` (the `contact_<hoof>` sensors: ground reaction force on
  each sole, world frame, and the force-weighted contact centroid): `put_model` refuses them. The
  MJX model reduces them with "none" (same dimension and address, so sensordata keeps its layout)
  and their six columns are overwritten with the same quantity computed in JAX from MJX's contact
  data (`mjx_model.hoof_wrench`): per contact, the contact-frame force decoded from the constraint
  forces of either friction cone (`contact_force_dim`), rotated to the world frame (the floor is geom1, so it is the force
  on the hoof), summed over the hoof's contacts, and the contact points averaged with each
  contact's force magnitude as weight (zeros without contact). On C MuJoCo this reconstruction
  equals the netforce sensor to 1e-15 over a walk (checked while building this).
- Box-plane collision exists in MJX but keeps only the box corners within 1 mm of the deepest one
  ("manifold points within a 1mm skin depth"), where C MuJoCo keeps every corner below the plane:
  a sole rolling onto its toe lost its shallower corners, and a walk's speed and duty factor moved
  by up to 10 % / 0.09 against C in float64. The MJX model gives each sole's collisions to four
  spheres of radius CORNER_RADIUS_M at its bottom corners (same contact points to 1e-6 m, same
  friction, condim, solref/solimp, mass 0; the box stays, not colliding). One step from the same
  state then matches C to ~1e-6 relative in the contact forces (tests/physics/test_mjx_agreement.py).
- Touch sensors, frame sensors (xbody), jointpos/jointvel/actuatorfrc, both friction cones,
  the Newton solver and the implicitfast integrator are supported as they are: a step without
  contact matches C to 1e-14. SimConfig.integrator "implicit" is not in MJX and raises an error.
- Divergence: C MuJoCo flags an unstable step and resets (the time column then stops advancing);
  MJX never resets. The time column is filled with t0 + (k+1) dt, so divergence is read from NaN
  or the joint-speed limit (`max_qvel`), which `divergence_step` checks as well.
- Perturbations (kick, push) are `xfrc_applied` computed inside the scan from each candidate's step
  indices (the rounding of `BatchSimulator.perturbation_forces`), so no (B, T, nbody, 6) table goes
  to the device; friction is set on the model before it goes to the device, as for the C path.

Precision: float64 by default (JAX x64, for this simulator's arrays only); float32 on request.
Measured on CPU JAX, base gait at 180, 365 and 1825 days and 5 perturbed candidates each (period x
U(0.9, 1.1), gains x U(0.8, 1.25)), 2 cycles, MJX against C MuJoCo:
- float64: fall flags 18/18 agree; speed error max 2.1 % (median 0.1 %); duty factor error max
  0.036 (1 of 18 above 0.03), median 0.004.
- float32: fall flags 18/18 agree; speed error max 251 % (median 6 %); duty factor error max 0.19
  (median 0.04). A float32 step differs from C by ~1e-7 in qpos and ~1e-5 in qvel even without
  contact, and these gaits are chaotic (C itself moves speed by up to 33 % and duty factor by 0.07
  when kp changes by 1e-4): float32 is not good enough for the walk checks.
On an accelerator, float64 costs about 2x float32 on an H100/H200 (FP64 at half the FP32 rate);
consumer GPUs have far slower FP64. Metrics are always computed in float64 on the host.

Compiles: one XLA program per (model statics, batch size, step count, precision, record mode).
Model statics differ by age (touch-site sizes, keyframe, names): one compile per horse. Step
counts are rounded up to a multiple of `step_bucket` so generations whose longest period differs
share a program; the extra samples past every window's end + margin change no metric.

Determinism: the same inputs give the same bits run after run. XLA compiles one program per batch
shape, and a candidate alone and inside a batch of 3 differ by ~1e-8 (float64, measured): with
`batch_chunk=K` every batch runs as padded chunks of K through one program, and a candidate's rows
are then the same bits whatever the batch and its position in it (tested).

Speed: on CPU, MJX is far slower than C MuJoCo (bench/mjx.py --quick --precision float32 here,
batch 75, 1 cycle: 3.0-3.2 candidates/s against 76-80 for C MuJoCo on 2 threads, 25x fewer;
float64: 4.4 k candidate-steps/s at batch 8, 2.5 k at batch 16). GPU figures: not yet measured.

The CPU stall (float64, batch 75: the first call never returned, CPU idle) is a deadlock in jaxlib's
CPU LAPACK kernels, not the solver: all threads parked, two of them in `lapack_dpotrf_ffi` ->
`jax::ParallelBatchMap` -> `BlockingCounter::Wait` (gdb, jax/jaxlib 0.10.2, 2 cores). A batched
Cholesky (nv x nv = 28 x 28, in MJX's Newton solve) splits its batch over XLA's intra-op
pool once batch x cost >= 2e5 FLOP (jaxlib `GetLapackBatchChunkSize`; cost n^3/3 = 7.3e3 per
matrix: batches of 28 and more), then blocks its pool thread until the pieces finish; two such calls
running at once (XLA runs independent operations concurrently) hold both threads of a 2-thread
pool and wait for each other's pieces forever (a race: float32 at batch 75 happened to pass).
Capping `opt.iterations`/`ls_iterations` cannot help (no lane is iterating) and none is set:
the agreement test is unchanged. `XLA_FLAGS=--xla_cpu_multi_thread_eigen=false` did not help
either (measured: still stalled). The fix: on a CPU device every batch runs in chunks of at most
CPU_MAX_CHUNK lanes, below the split threshold, so the kernel never leaves its thread (batch 75
in float64 then runs: `bench/mjx.py --quick`, chunks of 8, 4.6 candidates/s against 42.5 for C
MuJoCo on the same 2 busy cores). Accelerators use cuSOLVER, not this code.

MJX internals used: `mujoco.mjx._src.support.contact_force_dim` and `Data._impl.contact` (the JAX
implementation's contact arrays), as MJX's own sensor code uses them; checked against MJX 3.17 (the
[mjx] extra pins mujoco-mjx < 4.1, the last release that accepts mujoco 4.0).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, fields, replace
from functools import partial
from typing import Any

import mujoco
import numpy as np

from equigait.anatomy import names
from equigait.gait.model import Gait
from equigait.physics.metrics import Windows, compute_metrics
from equigait.physics.metrics_types import Metrics
from equigait.physics.mjx_model import check_config, hoof_wrench, import_mjx, mjx_model
from equigait.physics.rollout import BatchResult, BatchSimulator, _as_batch, _quiet_mujoco
from equigait.physics.sim_config import SimConfig

BACKENDS = ("mujoco", "mjx")
PRECISIONS = ("float32", "float64")
METRICS_CHUNK = 512
# Lanes per program on a CPU device: below jaxlib's batched-LAPACK split (28 lanes for the 28 x 28
# Cholesky, see the module docstring), where larger CPU batches can deadlock; 8 rather than 16
# because CPU MJX steps more candidates per second at 8 lanes (4.4 k against 2.5 k candidate-steps/s
# in float64, measured) and pads less in small batches.
CPU_MAX_CHUNK = 8
# batch_chunk="auto": fixed lanes per program, so a candidate's bits never depend on its batch (the
# executors split generations; sweep, search, selection and report batches differ in size):
# CPU_MAX_CHUNK on a CPU, ACCELERATOR_CHUNK elsewhere [ESTIMATE: above a run's largest batch (a
# generation of 75, a sweep of 32), so a generation is one program call; on a GPU unfilled lanes
# cost little; not yet measured on one].
AUTO_CHUNK = "auto"
ACCELERATOR_CHUNK = 256


def auto_chunk(device: Any) -> int:
    """The batch_chunk="auto" of a device: CPU_MAX_CHUNK on a CPU, else ACCELERATOR_CHUNK."""
    return CPU_MAX_CHUNK if getattr(device, "platform", "cpu") == "cpu" else ACCELERATOR_CHUNK


@dataclass(frozen=True)
class _Static:
    """What the jitted rollout needs that is fixed for a model (hashable: passed as a static arg)."""

    hooves: tuple[int, ...]  # body id of each hoof, HOOVES order
    contact_cols: tuple[int, ...]  # sensordata columns of the contact sensors, (force 3, pos 3) per hoof
    trunk: int
    record_state: bool


TOUCH_ZONE_HALF_M = 0.5  # every touch site's half-size on the device: holds any horse's sole


def one_program_for_every_size(mx: Any, m: mujoco.MjModel) -> Any:
    """The device model with the size-dependent fields that MJX keeps as numpy, and so hashes into
    the compiled program, set to the same values for every horse: horses of every age and
    conformation then share one compiled rollout instead of compiling one each (23-31 s apiece on
    a CPU; once per model of an experiment on a GPU). None changes a step or a sensor:
    - `site_size`: the horse's only sites are the hooves' touch zones, and a touch sensor counts
      the contacts of its site's body inside the zone; a hoof body's only colliding geom is its
      sole, so a zone holding the sole at any age counts the same contacts as the tight one;
    - `key_qpos`: keyframes are for resets, never read by a step;
    - `names` and the `name_*adr` addresses (the model's name holds the horse's age): names are
      looked up on the host (`mj_name2id` on the C model), never in a step;
    - `geom_rbound_hfield`: sizes height-field collision grids only, and the horse has none."""
    if m.nsite and not np.all(m.site_type == mujoco.mjtGeom.mjGEOM_BOX):
        return mx  # not the horse's touch zones: leave the model as it is
    fixed: dict[str, Any] = {
        "site_size": np.full_like(mx.site_size, TOUCH_ZONE_HALF_M),
        "key_qpos": np.zeros_like(mx.key_qpos),
        "names": b"",
    }
    for f in fields(mx):
        if f.name.startswith("name_") and isinstance(getattr(mx, f.name), np.ndarray):
            fixed[f.name] = np.zeros_like(getattr(mx, f.name))
    mx = mx.replace(**fixed)
    impl = getattr(mx, "_impl", None)
    if m.nhfield == 0 and impl is not None and hasattr(impl, "geom_rbound_hfield"):
        mx = mx.replace(_impl=impl.replace(geom_rbound_hfield=np.zeros_like(impl.geom_rbound_hfield)))
    return mx


def _rollout_fn(jax: Any, mjx: Any) -> Callable[..., Any]:
    """The jitted batch rollout (built once per process: jit caches compiled programs by shapes)."""
    jnp = jax.numpy

    @partial(jax.jit, static_argnames=("static",))
    def rollout(
        mx: Any,
        d0: Any,
        gain: Any,  # (B, nu, 10)
        bias: Any,  # (B, nu, 10)
        ctrl: Any,  # (B, T, nu)
        kick_step: Any,  # (B,) int, -1: none
        kick_force: Any,  # (nbody,) y force of the kick on every body
        push_start: Any,  # (B,) int
        push_end: Any,  # (B,) int (== start: none)
        push_force: Any,  # () y force on the trunk
        static: _Static,
    ) -> Any:
        cols = np.asarray(static.contact_cols)

        def one(gain: Any, bias: Any, ctrl: Any, kick_k: Any, push_a: Any, push_b: Any) -> Any:
            m = mx.replace(actuator_gainprm=gain, actuator_biasprm=bias)
            nbody = d0.xfrc_applied.shape[0]

            def body(carry: Any, u: Any) -> Any:
                d, k = carry
                fy = jnp.where(k == kick_k, kick_force, 0.0)
                fy = fy.at[static.trunk].add(jnp.where((k >= push_a) & (k < push_b), push_force, 0.0))
                xfrc = jnp.zeros((nbody, 6), dtype=d.qpos.dtype).at[:, 1].set(fy)
                d = mjx.step(m, d.replace(ctrl=u, xfrc_applied=xfrc))
                # d.sensordata and the contacts are of the pre-step state (mj_step's forward pass),
                # qpos/qvel of the post-step state: the rollout's sample/state row convention
                sd = d.sensordata.at[cols].set(hoof_wrench(jnp, mjx, m, d, static.hooves).reshape(-1))
                out = {"sd": sd, "speed": jnp.abs(d.qvel).max()}
                if static.record_state:
                    out["qpos"] = d.qpos
                    out["qvel"] = d.qvel
                return (d, k + 1), out

            return jax.lax.scan(body, (d0, jnp.zeros((), dtype=jnp.int32)), ctrl)[1]

        return jax.vmap(one)(gain, bias, ctrl, kick_step, push_start, push_end)

    return rollout


_ROLLOUT: dict[str, Callable[..., Any]] = {}


class MjxSimulator:
    """Simulates batches of gaits on one horse model with MJX; same `run` as `BatchSimulator`.

    precision: "float64" (JAX x64 for this simulator's arrays; the default: see the module docstring)
    or "float32". device: a `jax.Device` (default: JAX's default device). step_bucket: step counts
    are rounded up to a multiple of it (one compile serves many generations). batch_chunk: None runs
    the whole batch as one program (fastest; a candidate's last bits may depend on the batch size);
    an int runs fixed-size chunks, so each candidate's result is the same bits in any batch; "auto"
    (what `make_simulator` asks for) is `auto_chunk(device)`. On a CPU device no chunk exceeds
    CPU_MAX_CHUNK (the LAPACK deadlock in the module docstring).
    """

    def __init__(
        self,
        spec_or_model: Any,
        config: SimConfig | None = None,
        *,
        precision: str = "float64",
        device: Any = None,
        step_bucket: int = 256,
        batch_chunk: int | str | None = None,
        mass_kg: float | None = None,
        hip_height_m: float | None = None,
    ) -> None:
        self.config = config or SimConfig()
        check_config(self.config)
        if isinstance(spec_or_model, mujoco.MjModel):
            raise ValueError("the mjx backend builds its model from a HorseSpec, not an MjModel")
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        self.precision = precision
        if step_bucket < 1:
            raise ValueError(f"step_bucket must be >= 1, got {step_bucket}")
        # runs are padded to a multiple of step_bucket steps: each new step count is a new XLA
        # compile (tens of seconds), and a generation's longest period changes every generation;
        # samples past a window's end + margin never change its metrics (as in a mixed batch)
        self.step_bucket = int(step_bucket)
        bad_text = isinstance(batch_chunk, str) and batch_chunk != AUTO_CHUNK
        if bad_text or (isinstance(batch_chunk, int) and batch_chunk < 1):
            raise ValueError(f"batch_chunk must be >= 1, None or {AUTO_CHUNK!r}, got {batch_chunk!r}")
        self._jax, self._mjx = import_mjx()
        # one thread: the C simulator only lends its model, schedule, control table and metrics
        self._c = BatchSimulator(
            spec_or_model, replace(self.config, nthread=1), mass_kg=mass_kg, hip_height_m=hip_height_m
        )
        self.model = self._c.model
        self.layout = self._c.layout
        self.joints = self._c.joints
        self.t0 = self._c.t0
        self.initial_state = self._c.initial_state
        self.mass_kg = self._c.mass_kg
        self.hip_height_m = self._c.hip_height_m
        self.standing_height_m = self._c.standing_height_m
        self.device = device if device is not None else self._jax.devices()[0]
        chunk = auto_chunk(self.device) if batch_chunk == AUTO_CHUNK else batch_chunk
        self.batch_chunk: int | None = None if chunk is None else int(chunk)
        self._cpu = getattr(self.device, "platform", "cpu") == "cpu"

        base = self.model
        contact_ids = [
            mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_SENSOR, names.hoof_contact_sensor(h))
            for h in names.HOOVES
        ]
        if min(contact_ids) < 0:
            raise ValueError("model lacks the contact_<hoof> sensors of the names contract")
        cols: list[int] = []
        for i in contact_ids:
            adr, dim = int(base.sensor_adr[i]), int(base.sensor_dim[i])
            if dim != 6:
                raise ValueError(
                    f"sensor {names.hoof_contact_sensor(names.HOOVES[0])} must have 6 values (force pos)"
                )
            cols.extend(range(adr, adr + dim))
        hooves = tuple(
            mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, names.hoof_body(h)) for h in names.HOOVES
        )
        trunk = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self._static = _Static(hooves=hooves, contact_cols=tuple(cols), trunk=int(trunk), record_state=False)

        with self._precision():
            jnp = self._jax.numpy
            m = mjx_model(spec_or_model, self.config)
            self._check_same_layout(m)
            try:
                self._mx = one_program_for_every_size(self._mjx.put_model(m, device=self.device), m)
            except NotImplementedError as exc:
                raise ValueError(f"MJX cannot simulate this model: {exc}") from None
            d0 = self._mjx.make_data(self._mx, device=self.device)
            nq, nv = base.nq, base.nv
            self._d0 = d0.replace(
                time=jnp.asarray(self.t0, dtype=d0.qpos.dtype),
                qpos=jnp.asarray(self.initial_state[1 : 1 + nq], dtype=d0.qpos.dtype),
                qvel=jnp.asarray(self.initial_state[1 + nq : 1 + nq + nv], dtype=d0.qpos.dtype),
            )
        if precision not in _ROLLOUT:
            _ROLLOUT[precision] = _rollout_fn(self._jax, self._mjx)
        self._rollout = _ROLLOUT[precision]

    def _check_same_layout(self, m: mujoco.MjModel) -> None:
        base = self.model
        for f in ("nq", "nv", "nu", "nbody", "nsensordata"):
            if getattr(m, f) != getattr(base, f):
                raise ValueError(
                    f"MJX model differs from the C model in {f}: {getattr(m, f)} != {getattr(base, f)}"
                )
        if not np.array_equal(m.body_mass, base.body_mass):
            raise ValueError("MJX model differs from the C model in body_mass")

    @contextlib.contextmanager
    def _precision(self) -> Iterator[None]:
        with self._jax.enable_x64(self.precision == "float64"):
            yield

    # -- lifecycle (as BatchSimulator) ---------------------------------------------------------------
    def close(self) -> None:
        self._c.close()

    def __enter__(self) -> MjxSimulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- running -------------------------------------------------------------------------------------
    def schedule(self, gaits: Sequence[Gait]) -> tuple[Windows, int]:
        """The C path's windows; the step count rounded up to a multiple of step_bucket."""
        windows, nstep = self._c.schedule(gaits)
        return windows, -(-nstep // self.step_bucket) * self.step_bucket

    def perturbation_steps(self, windows: Windows, nstep: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(kick step (B,) or -1, push start (B,), push end (B,)): the steps whose applied forces
        `BatchSimulator.perturbation_forces` sets, by the same rounding."""
        cfg, dt = self.config, self.config.timestep
        nb = windows.period_s.shape[0]
        kick = np.full(nb, -1, dtype=np.int32)
        if cfg.kick_mps != 0.0:
            kick = np.minimum(np.rint(cfg.kick_cycle * windows.period_s / dt), nstep - 1).astype(np.int32)
        start = np.zeros(nb, dtype=np.int32)
        end = np.zeros(nb, dtype=np.int32)
        if cfg.push_n != 0.0:
            start = np.rint(cfg.push_cycle * windows.period_s / dt).astype(np.int32)
            end = start + np.int32(max(1, int(round(cfg.push_duration_s / dt))))
        return kick, start, end

    def run(
        self,
        gaits: Sequence[Gait],
        kp: np.ndarray,
        kv: np.ndarray,
        *,
        record_qpos: bool = False,
        record_trajectory: bool = False,
    ) -> BatchResult:
        """Simulate every gait with its gains (kp, kv: (B, nj) or (nj,), joint_names() order)."""
        nb, nj = len(gaits), len(self.joints)
        if nb == 0:
            raise ValueError("run() needs at least one gait")
        kp_b = _as_batch(kp, nb, nj, "kp")
        kv_b = _as_batch(kv, nb, nj, "kv")
        from equigait.physics.model import _gain_arrays

        for k, b in zip(kp_b, kv_b, strict=True):
            _gain_arrays(k, b, nj)  # the C path's validation of the gains
        windows, nstep = self.schedule(gaits)
        control = self._c.control_table(gaits, nstep)
        rows = self._simulate(windows, nstep, control, kp_b, kv_b, record_qpos or record_trajectory)
        sensordata, state = rows
        metrics = self.metrics_in_chunks(sensordata, state, control, windows)
        trajectory = self._c._trajectory(state, sensordata, control, windows) if record_trajectory else None
        if not record_qpos:
            return BatchResult(metrics=metrics, trajectory=trajectory)
        return replace(self._c._with_frames(metrics, state, windows, nstep), trajectory=trajectory)

    def simulate_rows(
        self, gaits: Sequence[Gait], kp: np.ndarray, kv: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Windows]:
        """(sensordata (B, T, nsensor), state (B, T, nstate), control (B, T, nu), windows): the raw
        rows `run` computes metrics from (for benchmarks and agreement checks)."""
        nb, nj = len(gaits), len(self.joints)
        windows, nstep = self.schedule(gaits)
        control = self._c.control_table(gaits, nstep)
        sd, state = self._simulate(
            windows, nstep, control, _as_batch(kp, nb, nj, "kp"), _as_batch(kv, nb, nj, "kv"), False
        )
        return sd, state, control, windows

    def _simulate(
        self,
        windows: Windows,
        nstep: int,
        control: np.ndarray,
        kp: np.ndarray,
        kv: np.ndarray,
        record_state: bool,
    ) -> tuple[np.ndarray, np.ndarray]:
        jax = self._jax
        base = self.model
        nb = kp.shape[0]
        # per-candidate actuator parameters, exactly as model.set_gains writes them
        gain = np.broadcast_to(base.actuator_gainprm, (nb, *base.actuator_gainprm.shape)).copy()
        bias = np.broadcast_to(base.actuator_biasprm, (nb, *base.actuator_biasprm.shape)).copy()
        gain[:, :, 0] = kp
        bias[:, :, 0] = 0.0
        bias[:, :, 1] = -kp
        bias[:, :, 2] = -kv
        kick, push_a, push_b = self.perturbation_steps(windows, nstep)
        kick_force = base.body_mass * (self.config.kick_mps / self.config.timestep)
        static = replace(self._static, record_state=record_state)
        # fixed-size chunks (batch_chunk): every chunk runs the same compiled program, and a lane's
        # result depends on the program only, not on its position or its neighbours, so a
        # candidate gets the same bits in any batch; the last chunk is padded with its last candidate
        chunk = nb if self.batch_chunk is None else self.batch_chunk
        if self._cpu:
            chunk = min(chunk, CPU_MAX_CHUNK)  # jaxlib's LAPACK deadlock (module docstring)
        order = np.minimum(np.arange(-(-nb // chunk) * chunk), nb - 1)
        parts = []
        with self._precision(), _quiet_mujoco():
            dtype = self._d0.qpos.dtype
            put = partial(jax.device_put, device=self.device)
            for lo in range(0, order.size, chunk):
                idx = order[lo : lo + chunk]
                out = self._rollout(
                    self._mx,
                    self._d0,
                    put(np.asarray(gain[idx], dtype=dtype)),
                    put(np.asarray(bias[idx], dtype=dtype)),
                    put(np.asarray(control[idx], dtype=dtype)),
                    put(kick[idx]),
                    put(np.asarray(kick_force, dtype=dtype)),
                    put(push_a[idx]),
                    put(push_b[idx]),
                    put(np.asarray(self.config.push_n, dtype=dtype)),
                    static=static,
                )
                parts.append(jax.device_get(out))
        out = {k: np.concatenate([p[k] for p in parts])[:nb] for k in parts[0]}
        sensordata = np.asarray(out["sd"], dtype=np.float64)
        nq, nv = base.nq, base.nv
        if record_state:
            state = np.empty((nb, nstep, self.initial_state.size))
            state[:] = self.initial_state  # act/mocap/userdata (none in the horse) stay as at the start
            state[:, :, 1 : 1 + nq] = out["qpos"]
            state[:, :, 1 + nq : 1 + nq + nv] = out["qvel"]
        else:
            # compute_metrics reads the state's time column and max |qvel| only (divergence_step):
            # a (time, max |qvel|) row with a layout whose qvel is column 1 gives it the same figures
            state = np.empty((nb, nstep, 2))
            state[:, :, 1] = out["speed"]
        state[:, :, 0] = self.t0 + self.config.timestep * np.arange(1, nstep + 1)
        return sensordata, state

    def metrics_in_chunks(
        self, sensordata: np.ndarray, state: np.ndarray, control: np.ndarray, windows: Windows
    ) -> Metrics:
        """`metrics_of` over METRICS_CHUNK candidates at a time: a candidate's metrics depend on its
        own rows only (metrics.margin_samples), and numpy's temporaries stay bounded at batch 8,192."""
        nb = sensordata.shape[0]
        parts = []
        for lo in range(0, nb, METRICS_CHUNK):
            s = slice(lo, min(nb, lo + METRICS_CHUNK))
            w = Windows(start=windows.start[s], end=windows.end[s], period_s=windows.period_s[s])
            parts.append(self.metrics_of(sensordata[s], state[s], control[s], w))
        if len(parts) == 1:
            return parts[0]
        joined: dict[str, Any] = {}
        for f in fields(Metrics):
            values = [getattr(p, f.name) for p in parts]
            if isinstance(values[0], np.ndarray):
                joined[f.name] = np.concatenate(values)
            elif isinstance(values[0], tuple):
                joined[f.name] = tuple(x for v in values for x in v)
            else:
                joined[f.name] = values[0]
        return Metrics(**joined)

    def metrics_of(
        self, sensordata: np.ndarray, state: np.ndarray, control: np.ndarray, windows: Windows
    ) -> Metrics:
        """`compute_metrics` of recorded rows: full-physics state rows, or (time, max |qvel|) rows."""
        layout = (
            self.layout
            if state.shape[2] == self.initial_state.size
            else replace(self.layout, qvel=slice(1, 2))
        )
        cfg = self.config
        return compute_metrics(
            sensordata, state, control, layout, windows, cfg, dt=cfg.timestep, t0=self.t0,
            mass_kg=self.mass_kg, hip_height_m=self.hip_height_m, standing_height_m=self.standing_height_m,
        )  # fmt: skip


def make_simulator(
    backend: str | None, spec_or_model: Any, config: SimConfig | None = None, **kwargs: Any
) -> Any:
    """A simulator with `run(gaits, kp, kv)`: "mujoco" (C MuJoCo, `BatchSimulator`) or "mjx";
    backend None: the config's `backend` field. The mjx simulator runs fixed chunks
    (batch_chunk="auto" unless given), so a candidate gets the same bits from `simulate`, `play` and
    every search, sweep or selection batch it is in, whatever executor split the batch."""
    backend = backend if backend is not None else (config or SimConfig()).backend
    if backend == "mujoco":
        return BatchSimulator(spec_or_model, config, **kwargs)
    if backend == "mjx":
        return MjxSimulator(spec_or_model, config, **{"batch_chunk": AUTO_CHUNK, **kwargs})
    raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
