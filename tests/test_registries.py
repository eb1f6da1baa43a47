"""The registries of endoforce.choices are the one list of each kind of choice: the dispatch
tables, the command line's choices and the study schema's allowed values all equal them."""

import numpy as np
import pytest

import endoforce.choices as choices
from endoforce import params
from endoforce.app.cli_options import (
    BaseChoice,
    CoatAlongChoice,
    CoatChoice,
    DirectionChoice,
    ForcesWallChoice,
    MembraneFormChoice,
    WallChoice,
)
from endoforce.app.shape_run import ShapeOptions
from endoforce.choices import (
    BASES,
    COAT_COORDINATES,
    COAT_MODELS,
    COAT_VARIANTS,
    DIRECTIONS,
    GROWTH_FRAMES,
    MEMBRANE_FORMS,
    WALLS,
    Registry,
)
from endoforce.forces import balance, coat, membrane
from endoforce.forces.meridian import mechanics
from endoforce.shapes import base, loads
from endoforce.study import StudyError, load_study
from endoforce.study.stages import FORCES_OPTIONS

REGISTRIES = [WALLS, MEMBRANE_FORMS, COAT_VARIANTS, COAT_MODELS, DIRECTIONS, COAT_COORDINATES,
              BASES, GROWTH_FRAMES]


def values(enum) -> tuple[str, ...]:
    return tuple(member.value for member in enum)


def study(**tables):
    data = {"study": {"name": "t", "wall": "spring"}, "vary": {"P0": [0.2]}}
    data.update(tables)
    return load_study(data)


@pytest.mark.parametrize("registry", REGISTRIES, ids=lambda r: r.label)
def test_every_entry_has_a_unique_name_and_a_one_line_description(registry: Registry):
    assert len(set(registry.names)) == len(registry) > 0
    for c in registry.choices:
        assert c.description and "\n" not in c.description
        assert registry.description(c.name) == c.description


@pytest.mark.parametrize("registry", REGISTRIES, ids=lambda r: r.label)
def test_an_unknown_name_is_refused_naming_the_allowed_ones(registry: Registry):
    with pytest.raises(ValueError, match=f"{registry.label}='nope' is not one of "
                                         f"{', '.join(registry.names)}$"):
        registry.check("nope")


def test_walls():
    assert tuple(balance.WALL_SOLVERS) == WALLS.graph == choices.WALL_MODELS
    assert balance.WALL_MODELS is choices.WALL_MODELS
    assert WALLS.names == (*WALLS.graph, "rigid", "none") == choices.FORCES_WALLS
    assert values(WallChoice) == WALLS.graph
    assert values(ForcesWallChoice) == WALLS.names
    for name in WALLS.names:  # a study runs the forces stage of endoforce forces
        assert study(vary={"wall": [name]}).points()[0].wall == name
    with pytest.raises(StudyError,
                       match="wall='rubber' is not one of continuum, spring, rigid, none"):
        study(vary={"wall": ["rubber"]})


def test_the_balance_refuses_an_unknown_wall():
    import numpy as np

    from endoforce.forces.meridian.geometry import Meridian
    from endoforce.forces.shape import GaussianShape
    from endoforce.params import Params

    m = Meridian.from_graph(GaussianShape.from_params(Params()), np.linspace(0.0, 100.0, 101))
    with pytest.raises(ValueError,
                       match="wall='rubber' is not one of continuum, spring, rigid, none"):
        balance.solve_balance(m, Params(), wall="rubber")


def test_membrane_forms():
    assert tuple(membrane.FORMS) == MEMBRANE_FORMS.names
    assert MEMBRANE_FORMS.offered == ("full", "paper")  # small_slope is for tests
    assert values(MembraneFormChoice) == MEMBRANE_FORMS.offered
    assert FORCES_OPTIONS["membrane_form"] == MEMBRANE_FORMS.offered


def test_coat_variants():
    assert tuple(coat.VARIANTS) == COAT_VARIANTS.names == params.CGP_VARIANTS
    for name in COAT_VARIANTS:
        assert study(vary={"cgp_variant": [name]}).points()[0].params.cgp_variant == name
    with pytest.raises(StudyError, match="cgp_variant='cubic' is not one of"):
        study(vary={"cgp_variant": ["cubic"]})


def test_coat_models():
    """The shape equation has a term for every coat model but "auto", which the balance
    resolves to one of them (docs/model.md §4); the command line and studies offer auto (the
    default), flat and full."""
    assert tuple(mechanics.COAT_TERMS) == choices.COAT_TERM_MODELS == mechanics.COAT_MODELS
    assert COAT_MODELS.names == ("auto", *choices.COAT_TERM_MODELS)
    assert values(CoatChoice) == COAT_MODELS.offered == choices.COATS == ("auto", "flat", "full")
    assert FORCES_OPTIONS["coat"] == COAT_MODELS.offered
    for name in COAT_MODELS.offered:
        assert dict(study(forces={"coat": name}).points()[0].forces_options)["coat"] == name
    with pytest.raises(StudyError, match="coat='fll' is not one of 'auto', 'flat', 'full'"):
        study(forces={"coat": "fll"})


def test_force_directions():
    assert DIRECTIONS.names == choices.FORCE_DIRECTIONS == mechanics.FORCE_DIRECTIONS
    assert loads.FORCE_DIRECTIONS == DIRECTIONS.names
    assert values(DirectionChoice) == DIRECTIONS.names
    for name in DIRECTIONS:
        assert loads.ActinLoad(direction=name).direction == name


def test_coat_coordinates():
    assert tuple(coat.COORDINATES) == COAT_COORDINATES.names == choices.COAT_ALONG
    assert mechanics.COAT_ALONG == COAT_COORDINATES.names
    assert values(CoatAlongChoice) == COAT_COORDINATES.names
    for name in ("off", *COAT_COORDINATES):
        assert ShapeOptions(coat=name).coat == name
    with pytest.raises(ValueError, match="coat='volume' is not one of off, arc, area"):
        ShapeOptions(coat="volume")


def test_inversion_methods():
    from endoforce.app.cli_options import InvertMethod
    from endoforce.inverse import METHODS, invert

    assert tuple(METHODS) == choices.INVERSION_METHODS.names
    assert values(InvertMethod) == choices.INVERSION_METHODS.offered
    with pytest.raises(ValueError, match="method='newton' is not one of gauss-newton, paper"):
        invert(np.linspace(0.0, 100.0, 11), np.zeros(11), params.Params(), method="newton")


def test_growth_frames():
    from endoforce.actin.options import GrowthOptions
    from endoforce.app.cli_options import GrowthFrameChoice

    assert values(GrowthFrameChoice) == GROWTH_FRAMES.offered == GROWTH_FRAMES.names
    for name in GROWTH_FRAMES:
        assert GrowthOptions(growth_frame=name).growth_frame == name
    with pytest.raises(ValueError, match="growth_frame='spatial' is not one of material, "
                                         "membrane"):
        GrowthOptions(growth_frame="spatial")


def test_bases():
    from endoforce.shapes.forward import ForwardProblem

    assert tuple(base.BASE_CONDITIONS) == BASES.names
    assert base.WALL_BASES == tuple(n for n in BASES if n != "far")
    assert values(BaseChoice) == BASES.offered == BASES.names
    for name in BASES:
        assert ShapeOptions(base=name).base == name
        assert ForwardProblem(kappa_B=80.0, lambda_far=0.1, base=name).base == name
    with pytest.raises(ValueError, match="base='wall' is not one of fixed, free, contact, far"):
        ShapeOptions(base="wall")
