"""The seed's qualitative claims, as printed (formulas="seed") and with the verified closed forms.

docs/claims.md records which survive.
"""

import pytest

from deltagas.claims import CLAIMS, evaluate_claims

EXPECTED = {
    # claim key: (holds with the printed forms, holds with the verified forms)
    "ns_decrease": (True, True),
    "mu_sign_change": (True, True),
    "mu_st_negative": (True, True),
    "kappa_st_25pct": (True, False),
    "eta_st_increases": (True, True),
    "zeta1_st_decreases": (True, True),
    "kappa_st_minimum": (True, False),
    "mu_st_minimum": (True, True),
}


@pytest.fixture(scope="module")
def claims():
    return {f: {c.key: c for c in evaluate_claims(f)} for f in ("seed", "verified")}


@pytest.mark.parametrize("key", [k for k, _, _ in CLAIMS])
def test_claim_with_printed_formulas(claims, key):
    assert claims["seed"][key].holds is EXPECTED[key][0], claims["seed"][key].detail


@pytest.mark.parametrize("key", [k for k, _, _ in CLAIMS])
def test_claim_with_verified_formulas(claims, key):
    assert claims["verified"][key].holds is EXPECTED[key][1], claims["verified"][key].detail


def test_kappa_drop_numbers(claims):
    # as printed: 26.6% below the elastic value; verified: 16.5%
    assert "26.6%" in claims["seed"]["kappa_st_25pct"].detail
    assert "16.5%" in claims["verified"]["kappa_st_25pct"].detail
