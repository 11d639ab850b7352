"""Memory of a batch of rollouts: growable buffers and the bound on what one rollout call holds."""

from __future__ import annotations

import numpy as np

# The most bytes of recorded state, sensor data and controls one rollout call holds; a larger batch
# is simulated in balanced sub-batches one after another (every candidate's metrics depend on its
# own samples only, so the result is the same bit for bit). [ESTIMATE] 512 MiB: the final
# selection's 24 candidates x 20 cycles at 1 ms held 6.3 GB at once (measured peak RSS) and a
# 48-candidate one was killed for memory on a 23 GB machine; a sub-batch of a few candidates still
# keeps every thread busy.
MAX_BATCH_BYTES = 512 * 2**20


class Buffer:
    """A growable flat float64 buffer handing out C-contiguous views of any shape."""

    def __init__(self) -> None:
        self._flat = np.empty(0)

    def view(self, *shape: int) -> np.ndarray:
        size = int(np.prod(shape))
        if self._flat.size < size:
            self._flat = np.empty(size)
        return self._flat[:size].reshape(shape)
