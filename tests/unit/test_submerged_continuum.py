"""Case writers of the submerged mixture solver (no solver run)."""
from __future__ import annotations

import re

import numpy as np
import pytest

from slumplab.engines import submerged_continuum as sub


@pytest.mark.parametrize("change, word", [({"permeability": {"model": "Ergun"}}, "permeability.model"),
                                          ({"initial_excess": "drained"}, "initial_excess"),
                                          ({"phi_contact": 0.7}, "phi_contact"),
                                          ({"consolidation": "drained"}, "consolidation")])
def test_bad_properties_are_refused_by_name(change, word):
    with pytest.raises(ValueError, match=word):
        sub.MixtureProperties(**change)


def test_column_holds_the_bed_it_was_asked_for(tmp_path):
    """The written solid volume per unit area is phi0 x bed height, the cut cell included."""
    mp = sub.MixtureProperties()
    case = sub.write_column_case(tmp_path / "c", mp, 0.04, 0.0213, 0.58, 40, end_time=0.1,
                                 write_interval=0.1)
    text = (case / "0" / "alpha.solid").read_text()
    body = text[text.index("List<scalar>"):]
    values = np.array([float(v) for v in re.findall(r"^[-0-9.eE+]+$", body.split("(", 1)[1], re.M)])
    assert len(values) == 40
    assert values.sum() * (0.04 / 40) == pytest.approx(0.58 * 0.0213, rel=1e-12)
    props = (case / "constant" / "mixtureProperties").read_text()
    assert re.search(r"model\s+KozenyCarman;", props) and re.search(r"A\s+150", props)


@pytest.mark.parametrize("consolidation", ["coupled", "uncoupled"])
def test_the_consolidation_reaches_the_solver(tmp_path, consolidation):
    mp = sub.MixtureProperties(consolidation=consolidation)
    case = sub.write_incline_case(tmp_path / "i", mp, 25.0, 0.005, 0.58, 10, end_time=0.1,
                                  write_interval=0.1, correctors=9)
    props = (case / "constant" / "mixtureProperties").read_text()
    assert re.search(rf"consolidation\s+{consolidation};", props)
    assert re.search(r"nCorrectors\s+9;", (case / "system" / "fvSolution").read_text())
