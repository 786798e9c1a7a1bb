"""6D rotations and forward kinematics of the body joints, in PyTorch (for the FK loss).

6D layout (docs/dataset.md): the first two columns of the rotation matrix,
``[m00, m10, m20, m01, m11, m21]``; back to a matrix by Gram-Schmidt, as the Rust side does.
"""

from __future__ import annotations

import numpy as np
import torch


def rot6d_to_matrix(r6: torch.Tensor) -> torch.Tensor:
    """``[..., 6]`` -> ``[..., 3, 3]`` (columns a, b, a x b after Gram-Schmidt)."""
    a = r6[..., 0:3]
    b = r6[..., 3:6]
    x = a / a.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    b = b - (x * b).sum(-1, keepdim=True) * x
    y = b / b.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    z = torch.cross(x, y, dim=-1)
    return torch.stack([x, y, z], dim=-1)


class BodyFK:
    """Joint positions of the 20 target joints in the pelvis frame, for each frame of a window."""

    def __init__(self, skeleton: dict):
        names = skeleton["joints"] if isinstance(skeleton["joints"][0], str) else [j["name"] for j in skeleton["joints"]]
        parents = skeleton["parents"]
        index = {n: i for i, n in enumerate(names)}
        self.targets = [index[n] for n in skeleton["body_target_joints"]]
        root = index[skeleton["body_joints"][0]]
        slot = {root: -1}
        self.parent_slot: list[int] = []
        for s, j in enumerate(self.targets):
            p = parents[j]
            if p not in slot:
                raise ValueError(f"joint {names[j]}'s parent is not a body joint or comes later")
            self.parent_slot.append(slot[p])
            slot[j] = s

    def positions(self, pose6d: torch.Tensor, offsets: torch.Tensor) -> torch.Tensor:
        """``pose6d [B, F, 20*6]``, ``offsets [B, J, 3]`` (clip skeleton) -> ``[B, F, 20, 3]``."""
        b, f = pose6d.shape[:2]
        rot_local = rot6d_to_matrix(pose6d.reshape(b, f, len(self.targets), 6))
        off = offsets[:, self.targets, :].unsqueeze(1).expand(b, f, -1, -1)
        eye = torch.eye(3, dtype=pose6d.dtype).expand(b, f, 3, 3)
        zero = torch.zeros(b, f, 3, dtype=pose6d.dtype)
        rot_g: list[torch.Tensor] = []
        pos_g: list[torch.Tensor] = []
        for s, p in enumerate(self.parent_slot):
            pr = eye if p < 0 else rot_g[p]
            pp = zero if p < 0 else pos_g[p]
            pos_g.append(pp + (pr @ off[:, :, s, :].unsqueeze(-1)).squeeze(-1))
            rot_g.append(pr @ rot_local[:, :, s])
        return torch.stack(pos_g, dim=2)


def skeleton_joint_names(skeleton: dict) -> list[str]:
    joints = skeleton["joints"]
    return [j if isinstance(j, str) else j["name"] for j in joints]


def as_tensor(a: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))
