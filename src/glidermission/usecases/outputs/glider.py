"""Glider mission files: Slocum goto lists and yo files, the Seaglider targets and cmdfile."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _text_jobs(files: list[tuple[str, str]]) -> list[Job]:
    return [(name, lambda p, text=text: p.write_text(text, encoding="utf-8")) for name, text in files]


def _slocum(out: PlanOutputs) -> list[Job]:
    from ...export.glider_files import slocum_files

    return _text_jobs(slocum_files(out.package.mission, out.package.grid.cell_size_m))


def _seaglider(out: PlanOutputs) -> list[Job]:
    from ...export.glider_files import seaglider_files

    return _text_jobs(seaglider_files(out.package.mission, out.package.grid.cell_size_m))


SLOCUM = OutputFormat("slocum", "Slocum goto_lNN.ma and yoNN.ma", default=False, needs_mission=True, needs_crs=True,
                      files=(), jobs=_slocum, numbered=r"(goto_l|yo)[0-9][0-9]\.ma")
SEAGLIDER = OutputFormat("seaglider", "Seaglider targets and cmdfile.segments", default=False, needs_mission=True,
                         needs_crs=True, files=("targets", "cmdfile.segments"), jobs=_seaglider)
