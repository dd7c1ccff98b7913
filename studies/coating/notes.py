"""Phrases shared by the coating studies' notes, filled from the objects they describe."""

from __future__ import annotations

from spraybench.models.parts.plate import RectangularPlate


def grid_note(plate: RectangularPlate) -> str:
    """``"4 mm grid, 10 cm margin, 5 cm edge band"`` of a sampled plate."""
    return (f"{plate.resolution * 1000:g} mm grid, {plate.margin * 100:g} cm margin, "
            f"{plate.edge_band * 100:g} cm edge band")


def plate_size(plate: RectangularPlate) -> str:
    """``"30 × 50 cm"``: the plate's height (v) by length (u)."""
    return f"{plate.size_v * 100:.0f} × {plate.size_u * 100:.0f} cm"


__all__ = ["grid_note", "plate_size"]
