"""The one base of smca's settings models: a number that must be finite is finite.

pydantic accepts ``nan`` and ``inf`` for a ``float`` field (TOML and Python spell them
plainly), and a range such as ``ge=0`` lets ``inf`` through. No setting of a world, a
field, a link, a mind or a learner means anything at NaN or infinity, so every config
model derives from :class:`FiniteModel` and such a value is refused at validation,
naming the field, before anything is built from it. A field whose infinity does mean
something (a Rician K-factor of -inf dB is Rayleigh fading) says so on its own.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class FiniteModel(BaseModel):
    """A pydantic model whose float fields refuse NaN and infinities."""

    model_config = ConfigDict(allow_inf_nan=False)
