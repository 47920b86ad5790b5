"""amray: volume rendering of block-structured AMR data into numpy images.

>>> import amray
>>> h = amray.synth("data1")
>>> scene = amray.Scene(h)
>>> radiance, transmittance = scene.render()

- ``load(path)``, ``synth(preset, seed=None)``, ``from_yt(ds, fields=None)`` give a
  ``Hierarchy`` (levels, patches, fields, ``info()``);
- ``Scene(hierarchy)`` (or ``Scene.from_toml(text)``, ``Scene.load(path)``) mirrors the
  scene file of ``amray render --scene``; ``render()`` gives float32 ``(h, w, 3)``
  radiance and transmittance, ``save(path)`` writes PNG, EXR or NPY;
- ``projection(ds_or_hierarchy, field, axis)`` gives yt's ``ds.proj`` image on one pixel
  per finest cell.

Bad values raise ``ValueError``, ``TypeError`` or ``OSError`` with the library's message.
"""

from ._amray import BACKENDS, Hierarchy, Scene, load, synth
from ._yt import from_yt, projection

__all__ = ["BACKENDS", "Hierarchy", "Scene", "from_yt", "load", "projection", "synth"]
