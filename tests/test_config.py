"""Configuration: TOML loading, defaults, and clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from x33ftc_ctrl.data.config import Config, ConfigError, load_config
from x33ftc_ctrl.law.kinematics import Kinematics

REPO = Path(__file__).resolve().parents[1]


def test_paper_values_are_the_defaults() -> None:
    c = Config()
    assert (c.controller.c1, c.controller.rho1, c.controller.rho2) == (1.2, 2.5, 2.5)
    assert c.controller.eta_bar == (2000.0, 2000.0, 2000.0)
    assert (c.reference.bank_deg, c.reference.aoa_deg, c.reference.beta_deg) == (2.0, 4.0, 0.0)
    assert c.controller.kinematics is Kinematics.R2_PATH
    assert c.controller.virtual_control == "convergent"
    assert c.controller.switching == "boundary_layer"
    assert c.ftc.sigma_bar == 0.5


def test_shipped_default_toml_equals_the_defaults() -> None:
    assert load_config(REPO / "configs" / "default.toml") == Config()


def test_toml_overrides(tmp_path: Path) -> None:
    p = tmp_path / "c.toml"
    p.write_text('[controller]\nk1 = 0.5\nvirtual_control = "literal"\neta_bar = [1, 2, 3]\n'
                 '[fdo]\nthreshold = "paper"\n')
    c = load_config(p)
    assert c.controller.k1 == 0.5 and c.controller.virtual_control == "literal"
    assert c.controller.eta_bar == (1.0, 2.0, 3.0) and c.fdo.threshold == "paper"
    assert c.to_dict()["controller"]["k2"] == Config().controller.k2


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("[controller]\nk1 = -1.0\n", r"`controller.k1` must be in \(0.0, 1000.0\], got -1.0"),
        ("[controller]\neps2 = 0.0\n", r"`controller.eps2` must be in \(0.0"),
        ("[controller]\neps2 = 0.001\n", r"`controller.eps2` must be >= one control period"),
        ("[controller]\nswitching = \"tanh\"\n", r"`controller.switching` must be"),
        ("[controller]\nkinematics = \"R3\"\n",
         r"`controller.kinematics` must be 'R1', 'R2' or 'R2-path'"),
        ("[controller]\nk2 = \"big\"\n", r"`controller.k2` must be a number, got 'big'"),
        ("[controller]\neta_bar = [1, 2]\n", r"`controller.eta_bar` must be a number or a list"),
        ("[controller]\nkk = 1\n", r"\[controller\]: unknown key\(s\) kk"),
        ("[controller]\nallocation = \"qp\"\n",
         r"`controller.allocation` must be 'pseudo-inverse' or 'wls', got 'qp'"),
        ("[controller]\nwls_gamma = 0.0\n", r"`controller.wls_gamma` must be in \[1e-06, 1.0\]"),
        ("[controller]\nwls_gamma = 1e-8\n", r"`controller.wls_gamma` must be in \[1e-06, 1.0\]"),
        ("[fdo]\nlambda_obs = [5, 0, 5]\n", r"`fdo.lambda_obs\[1\]` must be in \(0.0"),
        ("[controller]\nintegral_ki = -0.1\n",
         r"`controller.integral_ki` must be in \[0.0, 1000.0\], got -0.1"),
        ("[controller]\nintegral_settle_s = 0.0\n",
         r"`controller.integral_settle_s` must be in \(0.0"),
        ("[controller]\nintegral_span_deg = 0.0\n",
         r"`controller.integral_span_deg` must be in \(0.0"),
        ("[controller]\nintegral_limit_deg_s = -1.0\n",
         r"`controller.integral_limit_deg_s` must be in \(0.0"),
        ("[controller]\nintegral_band_deg = \"wide\"\n",
         r"`controller.integral_band_deg` must be a number, got 'wide'"),
        ("[ftc]\nloe_bound = 1.0\n", r"`ftc.loe_bound` must be in \[0.0, 0.99\], got 1.0"),
        ("[ftc]\nenabled = 1\n", r"`ftc.enabled` must be true or false"),
        ("[gains]\nk1 = 1\n", r"unknown configuration section\(s\): gains"),
        ("k1 = \n", r"not valid TOML"),
    ],
)
def test_invalid_values_are_named(tmp_path: Path, text: str, pattern: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=pattern):
        load_config(p)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="configuration file not found"):
        load_config(tmp_path / "nope.toml")
