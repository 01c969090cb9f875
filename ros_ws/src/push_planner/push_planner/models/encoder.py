"""Residual mask encoder for CAP (the paper's frozen residual blocks), pre-trained as autoencoder.

ImageNet weights cannot be fetched here, so the encoder learns on our own 64 x 64 crops: a conv
stem and three strided residual blocks map a mask tiled to 3 channels (as the paper tiles masks
for its ResNet) to a 128-d code; a transposed-conv decoder reconstructs the mask (BCE loss).
`MaskEncoder.fused()` is the same encoder for inference with each BatchNorm folded into its
convolution (eval statistics), the stem reading the mask as one channel.
"""
from __future__ import annotations

import torch
from torch import nn


def tile_masks(masks: torch.Tensor) -> torch.Tensor:
    """(B, 64, 64) bool/{0,1} masks -> (B, 3, 64, 64) float."""
    return masks.float()[:, None].expand(-1, 3, -1, -1)


class ResidualBlock(nn.Module):
    """Basic ResNet block (two 3x3 convs, BatchNorm) with a strided 1x1 projection shortcut."""

    def __init__(self, c_in: int, c_out: int, stride: int = 2):
        super().__init__()
        self.body = nn.Sequential(
            nn.Conv2d(c_in, c_out, 3, stride, 1, bias=False), nn.BatchNorm2d(c_out), nn.ReLU(),
            nn.Conv2d(c_out, c_out, 3, 1, 1, bias=False), nn.BatchNorm2d(c_out))
        self.skip = nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride, bias=False),
                                  nn.BatchNorm2d(c_out))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(self.body(x) + self.skip(x))


class MaskEncoder(nn.Module):
    """(B, 3, 64, 64) -> (B, code): stem 64->32, blocks 32->16->8->4, flatten, linear."""

    def __init__(self, width: int = 16, code: int = 128):
        super().__init__()
        w = width
        self.width, self.code = width, code
        self.features = nn.Sequential(
            nn.Conv2d(3, w, 5, 2, 2, bias=False), nn.BatchNorm2d(w), nn.ReLU(),
            ResidualBlock(w, 2 * w), ResidualBlock(2 * w, 3 * w), ResidualBlock(3 * w, 4 * w))
        self.project = nn.Linear(4 * w * 4 * 4, code)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.project(self.features(x).flatten(1))

    def fused(self) -> 'FusedMaskEncoder':
        """The eval-mode encoder with BatchNorm folded in; rebuilt after a weight or statistic
        changes in place (load_state_dict, an optimiser step)."""
        if getattr(self, '_fused_tensors', None) is None:
            self._fused_tensors = (*self.parameters(), *self.buffers())
        key = tuple(t._version for t in self._fused_tensors)
        if getattr(self, '_fused_key', None) != key:
            self._fused, self._fused_key = FusedMaskEncoder(self), key
        return self._fused


def _fold(conv: nn.Conv2d, bn: nn.BatchNorm2d) -> tuple[torch.Tensor, torch.Tensor]:
    """(weight, bias) in float64 of the convolution followed by the eval-mode BatchNorm."""
    scale = bn.weight.double() / torch.sqrt(bn.running_var.double() + bn.eps)
    bias = (bn.bias.double() - bn.running_mean.double() * scale)
    if conv.bias is not None:
        bias = bias + conv.bias.double() * scale
    return conv.weight.double() * scale[:, None, None, None], bias


class FusedMaskEncoder:
    """Inference-only MaskEncoder: conv + BatchNorm as one convolution, folded in float64 and cast
    to float32; the stem's weights summed over the three tiled channels, so it reads (B, 64, 64)
    masks directly. Equal to the eval-mode MaskEncoder on tiled masks up to float32 rounding.
    Its convolutions run without oneDNN: at these sizes (2 crops, <= 64 channels) oneDNN's
    per-call overhead costs more than the arithmetic."""

    def __init__(self, encoder: MaskEncoder):
        with torch.no_grad():
            f = encoder.features
            w, b = _fold(f[0], f[1])
            self._stem = (w.sum(1, keepdim=True).float(), b.float(), f[0].stride, f[0].padding)
            self._blocks = [tuple(self._conv(conv, bn) for conv, bn in
                                  ((blk.body[0], blk.body[1]), (blk.body[3], blk.body[4]),
                                   (blk.skip[0], blk.skip[1]))) for blk in f[3:]]
            self._project = (encoder.project.weight.detach().clone(), encoder.project.bias.detach().clone())

    @staticmethod
    def _conv(conv: nn.Conv2d, bn: nn.BatchNorm2d) -> tuple:
        w, b = _fold(conv, bn)
        return w.float(), b.float(), conv.stride, conv.padding

    @staticmethod
    def _apply(x: torch.Tensor, conv: tuple) -> torch.Tensor:
        return nn.functional.conv2d(x, conv[0], conv[1], conv[2], conv[3])

    @torch.inference_mode()
    def __call__(self, masks: torch.Tensor) -> torch.Tensor:
        """(B, 64, 64) bool/{0,1} masks -> (B, code) features."""
        onednn = torch.backends.mkldnn.enabled
        torch.backends.mkldnn.enabled = False
        try:
            y = torch.relu(self._apply(masks.float()[:, None], self._stem))
            for first, second, skip in self._blocks:
                y = torch.relu(self._apply(torch.relu(self._apply(y, first)), second) + self._apply(y, skip))
        finally:
            torch.backends.mkldnn.enabled = onednn
        return nn.functional.linear(y.flatten(1), *self._project)


class MaskAutoencoder(nn.Module):
    """MaskEncoder + a decoder back to (B, 64, 64) logits, for pre-training the encoder."""

    def __init__(self, width: int = 16, code: int = 128):
        super().__init__()
        self.encoder = MaskEncoder(width, code)
        self._w = w = width
        self.expand = nn.Linear(code, 4 * w * 4 * 4)

        def up(c_in, c_out):
            return [nn.ConvTranspose2d(c_in, c_out, 4, 2, 1), nn.ReLU()]
        self.decoder = nn.Sequential(*up(4 * w, 3 * w), *up(3 * w, 2 * w), *up(2 * w, w),
                                     nn.ConvTranspose2d(w, 1, 4, 2, 1))

    def forward(self, masks: torch.Tensor) -> torch.Tensor:
        """(B, 64, 64) masks -> (B, 64, 64) reconstruction logits."""
        z = self.encoder(tile_masks(masks))
        x = torch.relu(self.expand(z)).view(-1, 4 * self._w, 4, 4)
        return self.decoder(x)[:, 0]

    def loss(self, masks: torch.Tensor) -> torch.Tensor:
        return nn.functional.binary_cross_entropy_with_logits(self(masks), masks.float())


def load_encoder(path) -> MaskEncoder:
    """MaskEncoder from models/encoder.pt (+ encoder.json), in eval mode."""
    from push_planner.models.weights import load_model
    return load_model(MaskEncoder, path)
