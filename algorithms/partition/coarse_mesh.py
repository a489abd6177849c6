"""The n x n coarse mesh superimposed on a W x H screen (Section 5.2).

W need not be divisible by n: mesh column c covers pixel columns [ceil(c W / n), ceil((c+1) W / n)),
so cells differ in width by at most one pixel and pixel column x lies in cell (x n) // W. Every cell
holds at least one pixel iff n <= W (and likewise for rows with H).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def integer_boxes(boxes: np.ndarray) -> np.ndarray:
    """Boxes as a C-contiguous integer array for the kernels: integer boxes as they are (int32
    boxes are not copied to int64), anything else converted to int64."""
    b = np.ascontiguousarray(boxes)
    return b if b.dtype.kind in "iu" else b.astype(np.int64)


@dataclass(frozen=True)
class CoarseMesh:
    width: int
    height: int
    n: int  # cells per side (n x n)

    def __post_init__(self) -> None:
        if self.n < 1 or self.n > min(self.width, self.height):
            raise ValueError(f"mesh n={self.n} must be in 1..min(W, H)={min(self.width, self.height)}")

    def col_start(self) -> np.ndarray:
        """(n+1,) first pixel column of each mesh column, and W at the end."""
        c = np.arange(self.n + 1, dtype=np.int64)
        return (c * self.width + self.n - 1) // self.n

    def row_start(self) -> np.ndarray:
        r = np.arange(self.n + 1, dtype=np.int64)
        return (r * self.height + self.n - 1) // self.n

    def cell_of_x(self, x) -> np.ndarray:
        return (np.asarray(x, dtype=np.int64) * self.n) // self.width

    def cell_of_y(self, y) -> np.ndarray:
        return (np.asarray(y, dtype=np.int64) * self.n) // self.height

    def cell_boxes(self, bboxes: np.ndarray) -> np.ndarray:
        """Pixel boxes (B,4) [xmin,ymin,xmax,ymax] -> inclusive mesh-cell boxes (B,4) int32."""
        b = np.asarray(bboxes, dtype=np.int64)
        out = np.empty(b.shape, dtype=np.int32)
        out[:, 0] = (b[:, 0] * self.n) // self.width
        out[:, 2] = (b[:, 2] * self.n) // self.width
        out[:, 1] = (b[:, 1] * self.n) // self.height
        out[:, 3] = (b[:, 3] * self.n) // self.height
        return out

    def expand_cells(self, cell_owner: np.ndarray) -> np.ndarray:
        """(n, n) owner per mesh cell [row, col] -> (H, W) owner per pixel."""
        rows = self.cell_of_y(np.arange(self.height))
        cols = self.cell_of_x(np.arange(self.width))
        return np.ascontiguousarray(cell_owner[rows[:, None], cols[None, :]])

    def pixel_rect(self, c0: int, r0: int, c1: int, r1: int) -> tuple[int, int, int, int]:
        """Inclusive mesh-cell rectangle -> inclusive pixel rectangle (x0, y0, x1, y1)."""
        cs, rs = self.col_start(), self.row_start()
        return int(cs[c0]), int(rs[r0]), int(cs[c1 + 1] - 1), int(rs[r1 + 1] - 1)
