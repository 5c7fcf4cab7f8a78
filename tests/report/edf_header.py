"""The fixed-width ASCII header of an EDF file (EDF spec), read directly, for
the tests' own checks beside an EDF reader's."""


class EdfHeader:
    def __init__(self, path):
        with open(path, "rb") as f:
            self.head = f.read(256)
            self.signals = int(self.head[252:256])
            self.sig = f.read(256 * self.signals)

    def field(self, offset, width, i):
        """Signal i's field at `offset` (× the signal count) of `width` bytes."""
        start = self.signals * offset + i * width
        return self.sig[start:start + width].decode("ascii").strip()

    def step(self, i):
        """Signal i's physical value of one digital step."""
        pmin, pmax = float(self.field(104, 8, i)), float(self.field(112, 8, i))
        dmin, dmax = int(self.field(120, 8, i)), int(self.field(128, 8, i))
        return (pmax - pmin) / (dmax - dmin)
