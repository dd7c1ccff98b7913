"""Coating studies: paint deposition on the seed's plate and the spray rules of its chapter II.

Each module exposes ``run(out_dir, *, quick=False) -> StudyResult``:

* :mod:`studies.coating.overlap`: the CV of an infinite raster against the pass overlap;
* :mod:`studies.coating.arcing`: the seed's "arcing 45° wastes 65 % of the paint";
* :mod:`studies.coating.sensitivity`: film against standoff and speed errors;
* :mod:`studies.coating.plate`: the seed's 3-pass plate, ideally executed;
* :mod:`studies.coating.coatopt`: the coat-optimal OCP against the rules (plate, cylinder).
"""
