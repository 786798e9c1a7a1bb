"""The two networks of Kim et al. 2023 (METHOD.md, sections 3.3 and 3.4), with their normalisation.

Both models keep their dataset statistics as buffers, so the exported graph takes *raw*
features and returns *raw* 6D rotations; training uses :meth:`forward_normalised` and an MSE
on normalised targets, exactly as the paper's eq. (2) and (3) on standardised data.

Body autoencoder: our exact reading of section 3.3
-------------------------------------------------
"The encoder has 4 layers; the hidden layers have 1024 nodes and the input data is joined onto
every hidden layer in a residual-connection manner ... it outputs a 300-dimensional latent z."
"The decoder has 4 layers, each hidden layer has 512 nodes ... z is joined onto every layer."

We read "4 layers" as **4 dense (Linear) layers in total**, the last of which is the output layer,
and "joined onto every hidden layer" as *concatenated onto the input of every layer that follows a
hidden layer* (the first layer already sees the input alone). With ``x`` the normalised 900-vector
(10 frames x 90, oldest first) and ``[a, b]`` concatenation::

    h1 = ELU(W1 x)                    900        -> 1024
    h2 = ELU(W2 [h1, x])              1024 + 900 -> 1024
    h3 = ELU(W3 [h2, x])              1024 + 900 -> 1024
    z  =     W4 [h3, x]               1024 + 900 -> 300      (linear: z is the code)

    g1 = ELU(V1 z)                    300        -> 512
    g2 = ELU(V2 [g1, z])              512 + 300  -> 512
    g3 = ELU(V3 [g2, z])              512 + 300  -> 512
    y  =     V4 [g3, z]               512 + 300  -> 1200 = 10 x 120   (linear: normalised 6D)

With ``root_output`` the last decoder layer also writes the root (``10 x 9`` more numbers:
per frame the pelvis joint's rotation as 6D in the frame's root frame and its position minus the
pelvis tracker's, docs/dataset.md), returned as a second output ``root_pose [B, 10, 9]``; the
pose output and its layout are unchanged.

With ``body_measurements`` (a *body-aware* model) the input row is the 900 window features followed
by the 10 body measurements of docs/dataset.md (the rest positions of the head, wrists and ankles
relative to the pelvis joint, normalised by their own statistics like every other input), so
``x`` is a 910-vector and every layer that sees the input sees the body too.

That is 7,404,748 parameters (~29.6 MB in fp32), which matches the ~7.5 M / ~30 MB of the
project notes; the other reading (4 hidden layers *plus* an output layer) would give ~9.8 M.
ELU follows every hidden layer; the latent and the output are linear (the paper puts ELU "in the
hidden layers"). Dropout (off in the paper config) is applied after each hidden ELU if enabled.

Hand network: section 3.4
-------------------------
"An FCN of 4 layers, 64 nodes per hidden layer, ELU." Read the same way as the body model:
4 Linear layers, 3 hidden of 64 units with ELU and a linear output layer::

    360 (3 frames x 120, t-1, t, t+1) -> 64 -> 64 -> 64 -> 180 (finger 6D at t)

43,124 parameters.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn


# numbers of tracksuit_features::BodyMeasurements, after the window in a body-aware input
BODY_MEASUREMENTS = 10


def _as_buffer(values, size: int, repeat: int = 1) -> torch.Tensor:
    t = torch.as_tensor(np.asarray(values, dtype=np.float32)).reshape(-1)
    if t.numel() != size:
        raise ValueError(f"statistics have {t.numel()} numbers, expected {size}")
    return t.repeat(repeat)


class BodyAutoencoder(nn.Module):
    """Window autoencoder: raw tracker features ``[B, 900]`` (``[B, 910]`` with the body
    measurements) -> raw 6D body pose ``[B, 10, 120]`` (and, with ``root_output``, the raw root
    ``[B, 10, 9]`` as a second output)."""

    def __init__(
        self,
        window: int = 10,
        frame_features: int = 90,
        pose_features: int = 120,
        encoder_layers: int = 4,
        encoder_hidden: int = 1024,
        latent: int = 300,
        decoder_layers: int = 4,
        decoder_hidden: int = 512,
        dropout: float = 0.0,
        input_mean=None,
        input_std=None,
        target_mean=None,
        target_std=None,
        root_output: bool = False,
        root_features: int = 9,
        root_mean=None,
        root_std=None,
        measurements: int = 0,
        measurement_mean=None,
        measurement_std=None,
    ):
        super().__init__()
        if encoder_layers < 2 or decoder_layers < 2:
            raise ValueError("encoder and decoder need at least 2 layers")
        self.window = window
        self.measurements = int(measurements)
        self.in_size = window * frame_features + self.measurements
        self.out_frames = window
        self.pose_features = pose_features
        self.out_size = window * pose_features
        self.root_output = bool(root_output)
        self.root_features = root_features if self.root_output else 0
        self.root_size = window * self.root_features
        self.encoder = nn.ModuleList()
        self.encoder.append(nn.Linear(self.in_size, encoder_hidden))
        for _ in range(encoder_layers - 2):
            self.encoder.append(nn.Linear(encoder_hidden + self.in_size, encoder_hidden))
        self.encoder.append(nn.Linear(encoder_hidden + self.in_size, latent))
        self.decoder = nn.ModuleList()
        self.decoder.append(nn.Linear(latent, decoder_hidden))
        for _ in range(decoder_layers - 2):
            self.decoder.append(nn.Linear(decoder_hidden + latent, decoder_hidden))
        self.decoder.append(nn.Linear(decoder_hidden + latent, self.out_size + self.root_size))
        self.act = nn.ELU()
        self.drop = nn.Dropout(dropout) if dropout > 0 else nn.Identity()
        ones_in, ones_out = np.ones(frame_features), np.ones(pose_features)
        mean = _as_buffer(input_mean if input_mean is not None else 0 * ones_in, frame_features, window)
        std = _as_buffer(input_std if input_std is not None else ones_in, frame_features, window)
        if self.measurements:
            ones_m = np.ones(self.measurements)
            mean = torch.cat([mean, _as_buffer(measurement_mean if measurement_mean is not None else 0 * ones_m, self.measurements)])
            std = torch.cat([std, _as_buffer(measurement_std if measurement_std is not None else ones_m, self.measurements)])
        self.register_buffer("input_mean", mean)
        self.register_buffer("input_std", std)
        self.register_buffer("target_mean", _as_buffer(target_mean if target_mean is not None else 0 * ones_out, pose_features, window))
        self.register_buffer("target_std", _as_buffer(target_std if target_std is not None else ones_out, pose_features, window))
        if self.root_output:
            ones_root = np.ones(root_features)
            self.register_buffer("root_mean", _as_buffer(root_mean if root_mean is not None else 0 * ones_root, root_features, window))
            self.register_buffer("root_std", _as_buffer(root_std if root_std is not None else ones_root, root_features, window))

    def encode(self, x_norm: torch.Tensor) -> torch.Tensor:
        h = self.drop(self.act(self.encoder[0](x_norm)))
        for layer in self.encoder[1:-1]:
            h = self.drop(self.act(layer(torch.cat([h, x_norm], dim=-1))))
        return self.encoder[-1](torch.cat([h, x_norm], dim=-1))

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        g = self.drop(self.act(self.decoder[0](z)))
        for layer in self.decoder[1:-1]:
            g = self.drop(self.act(layer(torch.cat([g, z], dim=-1))))
        return self.decoder[-1](torch.cat([g, z], dim=-1))

    def normalise_targets(self, y_raw: torch.Tensor) -> torch.Tensor:
        """``[B, 10, 120]`` or ``[B, 1200]`` raw 6D -> ``[B, 1200]`` normalised."""
        return (y_raw.reshape(y_raw.shape[0], -1) - self.target_mean) / self.target_std

    def normalise_roots(self, r_raw: torch.Tensor) -> torch.Tensor:
        """``[B, 10, 9]`` raw root targets -> ``[B, 90]`` normalised (root models only)."""
        return (r_raw.reshape(r_raw.shape[0], -1) - self.root_mean) / self.root_std

    def forward_both(self, x_raw: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Raw ``[B, in_size]`` -> normalised ``([B, 1200] pose, [B, 90] root or None)``."""
        x = (x_raw.reshape(x_raw.shape[0], -1) - self.input_mean) / self.input_std
        y = self.decode(self.encode(x))
        if not self.root_output:
            return y, None
        return y[:, : self.out_size], y[:, self.out_size :]

    def forward_normalised(self, x_raw: torch.Tensor) -> torch.Tensor:
        """Raw ``[B, 900]`` (or ``[B, 10, 90]``) -> normalised pose prediction ``[B, 1200]``."""
        return self.forward_both(x_raw)[0]

    def forward(self, features: torch.Tensor):
        pose, root = self.forward_both(features)
        pose = (pose * self.target_std + self.target_mean).reshape(-1, self.out_frames, self.pose_features)
        if root is None:
            return pose
        root = (root * self.root_std + self.root_mean).reshape(-1, self.out_frames, self.root_features)
        return pose, root


class HandNet(nn.Module):
    """Finger network: raw body 6D of frames t-1, t, t+1 ``[B, 360]`` -> raw finger 6D ``[B, 180]``."""

    def __init__(
        self,
        context_frames: int = 3,
        pose_features: int = 120,
        finger_features: int = 180,
        hand_layers: int = 4,
        hand_hidden: int = 64,
        dropout: float = 0.0,
        input_mean=None,
        input_std=None,
        target_mean=None,
        target_std=None,
    ):
        super().__init__()
        if hand_layers < 2:
            raise ValueError("the hand network needs at least 2 layers")
        self.in_size = context_frames * pose_features
        self.out_size = finger_features
        layers: list[nn.Module] = []
        width = self.in_size
        for _ in range(hand_layers - 1):
            layers += [nn.Linear(width, hand_hidden), nn.ELU()]
            if dropout > 0:
                layers.append(nn.Dropout(dropout))
            width = hand_hidden
        layers.append(nn.Linear(width, finger_features))
        self.net = nn.Sequential(*layers)
        ones_in, ones_out = np.ones(pose_features), np.ones(finger_features)
        self.register_buffer("input_mean", _as_buffer(input_mean if input_mean is not None else 0 * ones_in, pose_features, context_frames))
        self.register_buffer("input_std", _as_buffer(input_std if input_std is not None else ones_in, pose_features, context_frames))
        self.register_buffer("target_mean", _as_buffer(target_mean if target_mean is not None else 0 * ones_out, finger_features))
        self.register_buffer("target_std", _as_buffer(target_std if target_std is not None else ones_out, finger_features))

    def normalise_targets(self, y_raw: torch.Tensor) -> torch.Tensor:
        return (y_raw.reshape(y_raw.shape[0], -1) - self.target_mean) / self.target_std

    def forward_normalised(self, x_raw: torch.Tensor) -> torch.Tensor:
        x = (x_raw.reshape(x_raw.shape[0], -1) - self.input_mean) / self.input_std
        return self.net(x)

    def forward_both(self, x_raw: torch.Tensor) -> tuple[torch.Tensor, None]:
        """As the body model's: the normalised prediction and no root output."""
        return self.forward_normalised(x_raw), None

    def forward(self, body_pose_6d_context: torch.Tensor) -> torch.Tensor:
        return self.forward_normalised(body_pose_6d_context) * self.target_std + self.target_mean


def build_model(cfg: dict, stats: dict | None = None) -> nn.Module:
    """Model of ``cfg['kind']`` with the given normalisation ``stats`` (keys as the dataset files)."""
    m = cfg["model"]
    stats = stats or {}
    if cfg["kind"] == "body":
        return BodyAutoencoder(
            window=m["window"], frame_features=m["frame_features"], pose_features=m["pose_features"],
            encoder_layers=m["encoder_layers"], encoder_hidden=m["encoder_hidden"], latent=m["latent"],
            decoder_layers=m["decoder_layers"], decoder_hidden=m["decoder_hidden"], dropout=m["dropout"],
            input_mean=stats.get("input_mean"), input_std=stats.get("input_std"),
            target_mean=stats.get("target_mean"), target_std=stats.get("target_std"),
            root_output=m.get("root_output", False), root_features=m.get("root_features", 9),
            root_mean=stats.get("root_mean"), root_std=stats.get("root_std"),
            measurements=BODY_MEASUREMENTS if m.get("body_measurements", False) else 0,
            measurement_mean=stats.get("measurement_mean"), measurement_std=stats.get("measurement_std"),
        )
    if cfg["kind"] == "hand":
        return HandNet(
            context_frames=m["context_frames"], pose_features=m["pose_features"],
            finger_features=m["finger_features"], hand_layers=m["hand_layers"], hand_hidden=m["hand_hidden"],
            dropout=m["dropout"],
            input_mean=stats.get("input_mean"), input_std=stats.get("input_std"),
            target_mean=stats.get("target_mean"), target_std=stats.get("target_std"),
        )
    raise ValueError(f"unknown model kind {cfg['kind']!r} (expected 'body' or 'hand')")


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
