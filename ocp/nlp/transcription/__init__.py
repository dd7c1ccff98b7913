"""Transcriptions of a stage model into an Opti NLP, selected by name.

- ``"multiple-shooting"``: :class:`ocp.nlp.transcription.multiple_shooting.MultipleShooting` (RK4);
- ``"collocation"``: :class:`ocp.nlp.transcription.collocation.Collocation` (Legendre or Radau).
"""

from __future__ import annotations

from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.stage_model import StageModel
from spraybench.ocp.nlp.transcription.base import TranscribedOCP
from spraybench.ocp.nlp.transcription.collocation import Collocation
from spraybench.ocp.nlp.transcription.multiple_shooting import MultipleShooting
from spraybench.ocp.nlp.transcription.options import TranscriptionOptions
from spraybench.ocp.nlp.transcription.rows import ConstraintBlock

TRANSCRIPTIONS: dict[str, type[TranscribedOCP]] = {
    "multiple-shooting": MultipleShooting,
    "collocation": Collocation,
}


def transcribe(model: StageModel, options: TranscriptionOptions | None = None,
               scaling: Scaling | None = None) -> TranscribedOCP:
    """Build the NLP of ``model`` with the method named in ``options``.

    Args:
        model: the stage model.
        options: transcription options (default: multiple shooting, RK4, one step).
        scaling: scales (default: none).

    Returns:
        The :class:`TranscribedOCP` (its solver is not built yet).
    """
    opts = options or TranscriptionOptions()
    return TRANSCRIPTIONS[opts.method](model, opts, scaling)


__all__ = ["TRANSCRIPTIONS", "ConstraintBlock", "TranscribedOCP", "TranscriptionOptions",
           "transcribe"]
