"""Visibility-aware information gain: what no sensor has observed yet keeps its prior uncertainty.

The paper places curtains where the detector's binary entropy is high. Where the first look returned nothing
on an object the detector is *confidently negative* (its entropy is near 0), although nothing was measured
there: the paper's failure case (confident mistakes are never revisited). This module adds the missing term.

**Unobserved share** of a cell (bird's-eye grid on the camera xz-plane, the planner's map): the share ``u`` of
the objects the cell could hold that no sensor would have seen, in [0, 1].

* *Column model* (the default): every LiDAR return ends a ray from the sensor (the camera centre); the cells
  the ray crossed are observed free and the cell of the return is observed occupied (``u = 0``); every other
  cell (behind a return, outside every ray) has ``u = 1``.
* *Slab model* (``ground`` given): a LiDAR beam is a thin line, not the whole column above a cell. Where it
  crosses a cell at height ``h`` above the ground it would have hit an object standing there only if the object
  is taller than ``h``, so ``u = P(object height < h)`` (heights uniform in ``object_height_m``); a beam
  pitched up over a car's roof leaves the car unobserved. The ground is the plane under the vehicle, known from
  its attitude (an IMU, as KITTI's OXTS unit; the datasets' per-frame extrinsics). A cell keeps the smallest
  ``u`` of the rays that cross it; the return's own cell has ``u = 0``.
* Every illuminated curtain point observes its own cell (``u = 0``): a curtain is a vertical sheet (+-3 m)
  that senses every height where it is, returns or not.
* Optionally (``occlusion``) the cells behind a return on its ray get ``u = 0`` too: they are not observed, but
  a curtain placed there would see the surface that returned instead (its camera is next to the LiDAR), so
  nothing is left to gain there (without it, building interiors behind a wall count as unobserved).

**Utility.** The paper's appendix values sensing a cell by the information it yields, the entropy of the
belief about the cell. Where a cell was observed that belief is the detector's ``p`` (the entropy map);
where it was not, the detector's output is an extrapolation and the belief is the prior ``p0``, the chance
that a cell of the map holds an object, times the share of such objects no sensor could have seen. So

    U(cell) = max(H(p_detector), H(p0 * u))

keeps the paper's entropy term everywhere and raises unobserved cells to the prior's entropy (``u = 1``:
``H(p0)``). ``p0`` is the rate of positive anchors per anchor-grid cell in the camera's field of view on the
training data (see ``conf/experiment/synthetic_visibility.yaml`` for the measured value), i.e. it is derived,
not tuned. It may also be a map, ``p0(cell)``: the share of training frames in which the cell holds a positive
anchor (``benchmarks/prior_occupancy.py --map``; :func:`load_prior_map`), so that what the first look left
unobserved counts most where cars stand in the training streets (lanes and parking rows, not the facades).
"""

from __future__ import annotations

import math
from pathlib import Path

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.uncertainty import binary_entropy_bits

__all__ = ["load_prior_map", "observed_cells", "sensed_by_curtains", "unobserved_share", "visibility_utility"]


def _cell_index(grid: BevGrid, x: torch.Tensor, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(i, j) long cell indices of camera-xz points (nearest cell centre) and whether they lie on the grid."""
    i = torch.round((x - grid.x0) / grid.dx).long()
    j = torch.round((z - grid.z0) / grid.dz).long()
    inside = (i >= 0) & (i < grid.nx) & (j >= 0) & (j < grid.nz) & torch.isfinite(x) & torch.isfinite(z)
    return i, j, inside


def _flat(grid: BevGrid, b: torch.Tensor, i: torch.Tensor, j: torch.Tensor) -> torch.Tensor:
    """Index of cell (i, j) of sample b in a flattened (B, nx, nz) map."""
    return (b * grid.nx + i) * grid.nz + j


def unobserved_share(
    lidar_points: torch.Tensor,
    batch_size: int,
    grid: BevGrid,
    curtain_profiles: list[torch.Tensor] = (),
    ground: torch.Tensor | None = None,
    object_height_m: tuple[float, float] = (1.38, 1.75),
    lidar_origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    occlusion: bool = False,
) -> torch.Tensor:
    """The share of each cell's possible objects that no sensor would have seen (see module docstring).

    Args:
        lidar_points: (P, 5) the first look ``(batch_index, x, y, z, feature)``, **ego** frame (x forward,
            y left, z up, metres, origin at the camera), as ``ActivePerception`` carries clouds.
        batch_size: B.
        grid: the planner's camera-xz grid (the entropy map's).
        curtain_profiles: executed curtains so far, each (B, T, 2) camera (x, z), NaN on dark rays.
        ground: ``None`` (column model) or (B, 4) ego-frame ground planes ``(n, d)``, unit normal ``n`` pointing
            up: a point ``p`` is ``n . p + d`` metres above the ground (slab model).
        object_height_m: (lo, hi) the objects' heights, uniform (slab model only).
        lidar_origin: the LiDAR's position, ego frame, metres (slab model only: where the beams start).
        occlusion: cells behind a return (on its ray, up to the grid's far corner) get ``u = 0``: a curtain placed
            there would see the surface that returned instead (its camera is next to the LiDAR), so nothing is
            left to gain there.
    Returns:
        (B, nx, nz) float in [0, 1], the dtype of ``lidar_points``.
    """
    dev, dtype = lidar_points.device, lidar_points.dtype
    share = torch.ones(batch_size * grid.nx * grid.nz, dtype=dtype, device=dev)
    b = lidar_points[:, 0].long()
    end = lidar_points[:, 1:4]
    # cam x = -ego y, cam z = ego x; the ray to each return is sampled at half a cell
    reach = torch.sqrt(end[:, 0] ** 2 + end[:, 1] ** 2)
    step = 0.5 * min(grid.dx, grid.dz)
    n = int(math.ceil(float(reach.max()) / step)) + 1 if reach.numel() else 1
    t = torch.linspace(0.0, 1.0, n, device=dev, dtype=dtype)  # (n,), includes the return itself
    i, j, inside = _cell_index(grid, -end[:, 1:2] * t, end[:, 0:1] * t)  # (P, n)
    flat = _flat(grid, b.unsqueeze(1), i, j)
    if ground is None:
        seen = torch.zeros_like(flat, dtype=dtype)
    else:
        lo, hi = (float(v) for v in object_height_m)
        if not 0 <= lo < hi:
            raise ValueError(f"object_height_m must be (lo, hi) with 0 <= lo < hi, got {object_height_m}")
        origin = torch.tensor(lidar_origin, device=dev, dtype=dtype)
        plane = ground.to(dtype)[b]  # (P, 4)
        along = origin + (end - origin).unsqueeze(1) * t.view(1, -1, 1)  # (P, n, 3) points on the beam
        height = (along * plane[:, None, :3]).sum(-1) + plane[:, 3:4]
        seen = ((height - lo) / (hi - lo)).clamp(0.0, 1.0)
        seen[:, -1] = 0.0  # the return's own cell
    share.scatter_reduce_(0, flat[inside], seen[inside], reduce="amin")
    if occlusion and reach.numel():
        x_lo, x_hi, z_lo, z_hi = grid.extent()
        far = math.hypot(max(abs(x_lo), abs(x_hi)), max(abs(z_lo), abs(z_hi)))
        behind = torch.arange(1, int(math.ceil(far / step)) + 1, device=dev, dtype=dtype) * step  # metres past the return
        scale = 1.0 + behind / reach.clamp(min=1e-6).unsqueeze(1)  # (P, m) multiples of the return's position
        i, j, inside = _cell_index(grid, -end[:, 1:2] * scale, end[:, 0:1] * scale)
        share[_flat(grid, b.unsqueeze(1), i, j)[inside]] = 0.0
    share = share.view(batch_size, grid.nx, grid.nz)
    if len(curtain_profiles):
        share = share.masked_fill(sensed_by_curtains(batch_size, grid, curtain_profiles, dev), 0.0)
    return share


def sensed_by_curtains(batch_size: int, grid: BevGrid, curtain_profiles: list[torch.Tensor], device=None) -> torch.Tensor:
    """(B, nx, nz) bool: the cells the curtains' control points lie in (each profile (B, T, 2) camera (x, z),
    NaN on dark rays); a curtain senses where it is, returns or not."""
    sensed = torch.zeros(batch_size * grid.nx * grid.nz, dtype=torch.bool, device=device)
    for profile in curtain_profiles:
        i, j, inside = _cell_index(grid, profile[..., 0], profile[..., 1])  # (B, T)
        bb = torch.arange(profile.shape[0], device=profile.device).unsqueeze(1).expand_as(i)
        sensed[_flat(grid, bb, i, j)[inside].to(sensed.device)] = True
    return sensed.view(batch_size, grid.nx, grid.nz)


def observed_cells(lidar_points: torch.Tensor, batch_size: int, grid: BevGrid, curtain_profiles: list[torch.Tensor] = ()) -> torch.Tensor:
    """(B, nx, nz) bool: the cells some sensor ray has observed under the column model (``unobserved_share``
    is 0 there; arguments as there)."""
    return unobserved_share(lidar_points, batch_size, grid, curtain_profiles) == 0


def visibility_utility(entropy: torch.Tensor, unobserved: torch.Tensor, prior_occupancy: float | torch.Tensor) -> torch.Tensor:
    """``max(entropy, H(p0 * unobserved))`` (B, nx, nz), bits.

    ``entropy`` (B, nx, nz) bits; ``unobserved`` (B, nx, nz): the unobserved share in [0, 1]
    (:func:`unobserved_share`), or bool (True = unobserved, as ``~observed_cells``); ``prior_occupancy``: p0, a
    number in (0, 1) or a map (nx, nz) of values in [0, 1) on the same grid (:func:`load_prior_map`)."""
    if isinstance(prior_occupancy, torch.Tensor):
        if prior_occupancy.shape != entropy.shape[1:]:
            raise ValueError(f"the prior map is {tuple(prior_occupancy.shape)} cells but the planner's map is "
                             f"{tuple(entropy.shape[1:])}: measure it again on this detector's anchor grid "
                             "(benchmarks/prior_occupancy.py --map)")
        prior = prior_occupancy.to(device=entropy.device, dtype=entropy.dtype)
    elif not 0 < prior_occupancy < 1:
        raise ValueError(f"prior_occupancy must be in (0, 1), got {prior_occupancy}")
    else:
        prior = prior_occupancy
    floor = binary_entropy_bits(prior * unobserved.to(entropy.dtype))
    return torch.maximum(entropy, floor)


def load_prior_map(path: str | Path) -> torch.Tensor:
    """The prior map ``p0(cell)`` (nx, nz) float32 that ``benchmarks/prior_occupancy.py --map PATH`` wrote (a
    ``torch.save`` of ``{"prior": (nx, nz), ...}``), checked to hold shares in [0, 1)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"prior map {path} not found: write it with `python benchmarks/prior_occupancy.py --map {path}`, "
                                "or give prior_occupancy as a number")
    try:
        prior = torch.load(path, map_location="cpu", weights_only=True)["prior"]
    except Exception as e:  # a truncated or foreign file
        raise ValueError(f"{path} is not a prior map of benchmarks/prior_occupancy.py --map ({e})") from e
    if prior.dim() != 2 or not bool(((prior >= 0) & (prior < 1)).all()):
        raise ValueError(f"{path}: a prior map is (nx, nz) shares in [0, 1), got shape {tuple(prior.shape)}, "
                         f"range [{float(prior.min()):.3g}, {float(prior.max()):.3g}]")
    return prior.float()
