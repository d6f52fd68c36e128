"""make_noise and NOISE_KINDS: the names, the parameter check and its error messages."""

import pytest

from perlin_rl.noise import (
    EXPLORATIONS,
    NOISE_KINDS,
    check_exploration,
    exploration_params,
    make_noise,
)
from perlin_rl.noise.registry import noise_params


def test_noise_kinds():
    assert set(NOISE_KINDS) == {
        "white",
        "perlin",
        "harmonic_perlin",
        "dirty_perlin",
        "pink",
        "halfbeta",
        "colored",
        "ou",
    }


# The options of issue 11 appear in `params` only when set, so older snapshots stay valid.
_SET_ONLY = {
    "field": "perlin-noise",
    "restart": "never",
    "lines": "shared",
    "variance": "colorednoise",
}


def test_noise_params():
    assert noise_params("white") == ()
    assert noise_params("perlin") == (
        "k_speed",
        "k_offset",
        "normalize",
        "field",
        "restart",
        "lines",
    )
    assert noise_params("pink") == ("seq_len", "restart", "variance")
    assert noise_params("colored") == ("beta", "seq_len", "restart", "variance")
    for kind in NOISE_KINDS:
        names = set(noise_params(kind))
        options = {name: value for name, value in _SET_ONLY.items() if name in names}
        assert set(make_noise(kind, 2, seed=0).params) == names - set(options)
        proc = make_noise(kind, 2, seed=0, **options)
        assert set(proc.params) == names
        assert make_noise(kind, 2, seed=0, **proc.params).params == proc.params


def test_unknown_kind_lists_the_kinds():
    with pytest.raises(ValueError, match="unknown noise 'perlinn'; choose one of: white, perlin"):
        make_noise("perlinn", 3)


def test_unknown_parameter_is_named_with_the_accepted_ones():
    with pytest.raises(
        ValueError, match="noise 'pink' does not take 'beta'; choose one of: seq_len"
    ):
        make_noise("pink", 3, beta=2.0)
    with pytest.raises(
        ValueError, match="noise 'white' does not take 'k_speed'; it takes no parameters"
    ):
        make_noise("white", 3, k_speed=0.1)
    with pytest.raises(ValueError, match=r"'octave'.*choose one of: octaves, k_speed"):
        make_noise("harmonic_perlin", 3, octave=2)


def test_check_exploration_is_the_one_check_of_kinds_names_and_values():
    check_exploration("gsde", {"sde_sample_freq": 4})
    check_exploration("perlin", {"k_speed": 0.1})
    with pytest.raises(ValueError, match=r"unknown noise 'gsde'; choose one of: white, .*, ou$"):
        check_exploration("gsde", noise_only=True)
    with pytest.raises(ValueError, match=r"unknown noise 'perlinn'; choose one of: .*, ou, gsde$"):
        check_exploration("perlinn")
    with pytest.raises(
        ValueError, match="'gsde' does not take 'k_speed'; choose one of: sde_sample"
    ):
        check_exploration("gsde", {"k_speed": 0.1})
    with pytest.raises(ValueError, match=r"sde_sample_freq of 'gsde' must be an int, got 0\.5"):
        check_exploration("gsde", {"sde_sample_freq": 0.5})
    with pytest.raises(ValueError, match="k_speed"):
        check_exploration("perlin", {"k_speed": -1.0})
    assert exploration_params("gsde") == ("sde_sample_freq",)
    assert (*NOISE_KINDS, "gsde") == EXPLORATIONS
