"""The copies of pure functions kept for speed give what the functions they copy give, to the
bit: the hit constants (worked out once per match) against the functions that read them."""

from __future__ import annotations

from mirosot_sim.config import Config
from mirosot_sim.strike import model
from mirosot_sim.testing import config_with

CONFIGS = ("", "ball: {mass_kg: 0.05, robot_restitution: 0.3, diameter_m: 0.045}")


def _constants(config: Config) -> model.HitConstants:
    return model.hit_constants(config)


def test_the_hit_constants_are_the_functions_figures() -> None:
    for overrides in CONFIGS:
        config = config_with(overrides)
        k = _constants(config)
        assert k.per_robot_speed == model.ball_speed_after_hit(1.0, config)
        m_r, m_b = config.robot.mass_kg, config.ball.mass_kg
        assert k.restitution_1 * m_r / k.masses == (1.0 + config.ball.robot_restitution) * m_r / (
            m_r + m_b
        )
        assert k.contact == config.robot.size_m / 2.0 + config.ball.diameter_m / 2.0
        assert k.decel == config.ball.rolling_friction * config.physics.gravity_mps2
