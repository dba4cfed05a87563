"""Polygons with stretching immobilizing grasps (fingers in concave corners pushing apart).

Three come from the squeezing shapes of ``shapes.py`` (issue 2's reference shapes that have
stretching grasps at all); two are octilinear cups on the grid with closed-form answers; three
are seeded random C shapes (a thick ring with a mouth and a jagged inner wall), off the grid,
found by the search described in docs/stretch.md. ``C131`` is the polygon on which the thesis's
modified caging graph reports a wrong escape opening.
"""

from __future__ import annotations

from dataclasses import replace
from math import sqrt

from .shapes import BOTTLE, C_LIPS, S_ZIGZAG, Shape

__all__ = ["STRETCH_SHAPES", "CUP45", "VASE45", "C110", "C131", "C138", "stretch_by_name", "random_c_shape"]

CUP45 = Shape(
    name="cup45",
    vertices=((0, 0), (6, 0), (6, 2), (4, 2), (5, 1), (1, 1), (2, 2), (0, 2)),
    finger1=(1, 1),
    finger2=(5, 1),
    derivation=(
        "A cup whose inner walls lean in at 45 degrees: fingers in the bottom corners push apart (opening "
        "4). Finger 2 slides up the right wall (the foot of finger 1 on that wall's line lies beyond its "
        "end, so the opening falls all the way) to the lip (4,2), from which it leaves straight away from "
        "finger 1 over the rim: sigma_esc = |(4,2)-(1,1)| = sqrt 10; moving both fingers only does worse."
    ),
    closed_form=sqrt(10.0),
)

VASE45 = Shape(
    name="vase45",
    vertices=((0, 0), (8, 0), (8, 3), (5, 3), (7, 1), (1, 1), (3, 3), (0, 3)),
    finger1=(1, 1),
    finger2=(7, 1),
    derivation=(
        "A deeper 45-degree cup (opening 6): as for cup45, one finger slides up its wall to the lip while "
        "the other waits in its corner: sigma_esc = |(5,3)-(1,1)| = sqrt 20."
    ),
    closed_form=sqrt(20.0),
)

_C110 = (
    (12.338494959219943, 13.022068101197696),
    (8.916409267411037, 14.424991090814022),
    (5.237075379913373, 14.037991263438599),
    (2.582758445266613, 11.478584372576098),
    (1.287198727193072, 8.0),
    (2.36041599815639, 4.378642418205979),
    (5.343513866093598, 2.194615390024743),
    (8.964695244343606, 1.2364735160646916),
    (12.473624179296046, 2.8215117226668616),
    (10.338788180676389, 5.2927124203124745),
    (8.527070363299007, 4.461422174752437),
    (5.522487799711015, 4.380871986055897),
    (5.968552238846421, 5.302565352155627),
    (4.087457618900338, 7.557574475414743),
    (4.195933641424098, 7.961367125734641),
    (3.836381375549574, 9.05455216856168),
    (6.022749428098008, 11.649175022892011),
    (6.247029040149963, 12.353476373642614),
    (8.852144422346903, 11.13469277312824),
    (9.16499597693146, 10.768465246194204),
    (9.06404433152369, 10.390654909266907),
    (9.710648141015369, 9.980177813301198),
)

_C131 = (
    (13.105986350072536, 12.195972298284756),
    (8.394440391214166, 14.05851599369279),
    (3.254478491341975, 13.064525970264036),
    (1.9026309806565633, 8.0),
    (3.5963474827779294, 3.30032421161724),
    (8.413020738131673, 1.65609404251171),
    (12.83533187668402, 4.026444800955806),
    (9.97456395507468, 6.377352564491824),
    (9.854609307584344, 6.241502963078144),
    (9.37938442029348, 4.2836094869274906),
    (9.271363167666259, 3.879621311734346),
    (7.2726116080375895, 3.6423637815254786),
    (6.445306707338518, 5.064490682814516),
    (5.530906152995407, 4.390416576153258),
    (4.897364060214258, 5.583875068748149),
    (4.010999431012302, 6.403982649947931),
    (3.718706722962045, 7.314896577371143),
    (8.412441077987234, 10.701460941295975),
    (8.956565553444161, 11.793054708049528),
    (9.853119695663928, 11.546110927218175),
    (11.091244470682254, 10.540307646146449),
)

_C138 = (
    (12.962494503127475, 11.724748388466736),
    (10.288882920918436, 13.86859886988773),
    (6.758285923973991, 14.702897993168492),
    (3.4549612930041187, 12.995448730635788),
    (1.4496021697346029, 9.86605138819344),
    (1.8457760373897392, 6.246809054005663),
    (3.313363947131049, 2.848921729705009),
    (6.89818196629952, 2.052274972541185),
    (10.374425610310242, 1.9120732974372423),
    (12.822524570068428, 4.380310223138157),
    (11.727009174782477, 5.202582006121537),
    (10.704972803786639, 4.20536339656056),
    (9.111779305117022, 3.563117290576578),
    (4.642139760758878, 4.693466378976327),
    (5.7407034223126985, 5.904977846748565),
    (5.421456476655528, 6.719017431958943),
    (4.937092038029947, 7.045444104287945),
    (5.144888671747294, 7.140241336344791),
    (5.174678310516228, 10.409241347105775),
    (4.8708698756544795, 11.190584829252602),
    (6.877647202039768, 10.717510322457798),
    (7.7965981792641115, 11.06837800646984),
    (8.280581049214106, 11.366643196817382),
    (9.874852503600177, 11.252018463173698),
    (11.002170269496734, 10.253368515806587),
)

C110 = Shape(
    name="c110",
    vertices=_C110,
    finger1=_C110[11],
    finger2=_C110[18],
    derivation="Random C shape (seed 110): a grasp across the cavity. Reference only, general bound.",
)

C131 = Shape(
    name="c131",
    vertices=_C131,
    finger1=_C131[10],
    finger2=_C131[16],
    derivation=(
        "Random C shape (seed 131): the thesis's modified graph joins this grasp's corner node to the "
        "foot on the far side of a rectangle at the grasp's own opening 6.529 and so reports no cage; "
        "in contact space the two are apart above 6.34 (docs/stretch.md). Reference only."
    ),
)

C138 = Shape(
    name="c138",
    vertices=_C138,
    finger1=_C138[12],
    finger2=_C138[22],
    derivation="Random C shape (seed 138): two caging sets before the escape. Reference only.",
)

LIPS_STRETCH = replace(
    C_LIPS,
    name="c_lips_stretch",
    finger1=(7, 1.5),
    finger2=(3, 6.5),
    derivation="c_lips with the fingers in opposite inner corners of the jaws, pushing apart.",
    closed_form=None,
)
BOTTLE_STRETCH = replace(
    BOTTLE,
    name="bottle_stretch",
    finger1=(7, 1),
    finger2=(1, 9),
    derivation="bottle_handle with the fingers in opposite corners of the chamber, pushing apart.",
    closed_form=None,
    needs_tunnel=False,
    contact_only=None,
)
ZIGZAG_STRETCH = replace(
    S_ZIGZAG,
    name="s_zigzag_stretch",
    finger1=(2, 8),
    finger2=(6, 2),
    derivation="s_zigzag with the fingers in the far inner corners of the two slots, pushing apart.",
)

STRETCH_SHAPES: tuple[Shape, ...] = (LIPS_STRETCH, BOTTLE_STRETCH, ZIGZAG_STRETCH, CUP45, VASE45, C110, C131, C138)


def stretch_by_name(name: str) -> Shape:
    for s in STRETCH_SHAPES:
        if s.name == name:
            return s
    raise KeyError(name)


def random_c_shape(seed: int):
    """A seeded random C shape: outer radii 6 to 7, a jagged inner wall of radii 2.5 to 4.8, a mouth.

    This is the generator that found ``C110``, ``C131`` and ``C138`` (centred at (8, 8)).

    Returns
    -------
    (n, 2) float
    """
    import numpy as np

    rng = np.random.default_rng(seed)
    gap = rng.uniform(0.3, 0.9)
    n_out, n_in = int(rng.integers(6, 12)), int(rng.integers(6, 16))
    t_out = np.linspace(gap, 2 * np.pi - gap, n_out)
    t_in = np.sort(rng.uniform(gap, 2 * np.pi - gap, n_in))[::-1]
    r_out, r_in = rng.uniform(6, 7, n_out), rng.uniform(2.5, 4.8, n_in)
    t_in = np.concatenate([[2 * np.pi - gap], t_in, [gap]])
    r_in = np.concatenate([[r_in[0]], r_in, [r_in[-1]]])
    outer = np.column_stack([r_out * np.cos(t_out), r_out * np.sin(t_out)])
    inner = np.column_stack([r_in * np.cos(t_in), r_in * np.sin(t_in)])
    return np.concatenate([outer, inner]) + 8
