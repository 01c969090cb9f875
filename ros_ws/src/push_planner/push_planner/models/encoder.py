"""Residual mask encoder for CAP (the paper's frozen residual blocks), pre-trained as autoencoder.

ImageNet weights cannot be fetched here, so the encoder learns on our own 64 x 64 crops: a conv
stem and three strided residual blocks map a mask tiled to 3 channels (as the paper tiles masks
for its ResNet) to a 128-d code; a transposed-conv decoder reconstructs the mask (BCE loss).
`MaskEncoder.frozen` is its eval-mode forward pass for inference, with the BatchNorms folded.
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

    @torch.inference_mode()
    def frozen(self, masks: torch.Tensor) -> torch.Tensor:
        """(B, 64, 64) masks -> (B, code): forward(tile_masks(masks)) in eval mode, with every
        BatchNorm folded into the conv before it and the stem's three identical input channels
        summed into one: the same function up to float rounding (~1e-6), with fewer operations.
        The folded weights are recomputed whenever a parameter or buffer changes in place
        (load_state_dict, an optimiser step) or the module is moved or cast (.to); a tensor
        assigned anew to a submodule is not seen."""
        stem, blocks = self._folded_weights()
        y = torch.relu(nn.functional.conv2d(masks.float()[:, None], *stem))
        for body1, body2, skip in blocks:
            y = torch.relu(nn.functional.conv2d(torch.relu(nn.functional.conv2d(y, *body1)), *body2)
                           + nn.functional.conv2d(y, *skip))
        return nn.functional.linear(y.flatten(1), self.project.weight, self.project.bias)

    def _apply(self, fn, *args, **kwargs):
        self._tensors = self._folded = None     # .to() and casts may give the module new tensors
        return super()._apply(fn, *args, **kwargs)

    def _folded_weights(self):
        """((stem conv args), [(body conv 1, body conv 2, skip conv) args per block]), cached."""
        if getattr(self, '_tensors', None) is None:
            self._tensors = (*self.parameters(), *self.buffers())
        key = tuple(t._version for t in self._tensors)
        if getattr(self, '_folded', None) is None or self._folded[0] != key:
            f = self.features
            weight, bias, stride, padding = _fold(f[0], f[1])
            stem = (weight.sum(1, keepdim=True), bias, stride, padding)
            blocks = [(_fold(b.body[0], b.body[1]), _fold(b.body[3], b.body[4]), _fold(b.skip[0], b.skip[1]))
                      for b in f[3:]]
            self._folded = (key, (stem, blocks))
        return self._folded[1]


def _fold(conv: nn.Conv2d, bn: nn.BatchNorm2d) -> tuple:
    """(weight, bias, stride, padding) of the conv followed by the eval-mode bn, as one conv."""
    scale = bn.weight / torch.sqrt(bn.running_var + bn.eps)
    weight = conv.weight * scale[:, None, None, None]
    bias = bn.bias - bn.running_mean * scale + (conv.bias * scale if conv.bias is not None else 0.0)
    return weight.detach().contiguous(), bias.detach().contiguous(), conv.stride, conv.padding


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
