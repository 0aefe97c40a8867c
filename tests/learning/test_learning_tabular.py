import numpy as np
import pytest

from smca.learning import EpsilonSchedule, StateQuantiser, TabularQConfig, TabularQLearner

# A 5-state chain: action 0 steps left (bounded at 0), action 1 steps right; reaching
# state 4 ends the episode with +10, every other step costs 1.
N_STATES, GOAL, GAMMA = 5, 4, 0.9


def chain_step(s: int, a: int) -> tuple[int, float, bool]:
    s2 = max(s - 1, 0) if a == 0 else s + 1
    return s2, (10.0 if s2 == GOAL else -1.0), s2 == GOAL


def value_iteration(tol: float = 1e-12) -> np.ndarray:
    q = np.zeros((N_STATES, 2))
    while True:
        new = np.zeros_like(q)
        for s in range(GOAL):
            for a in range(2):
                s2, r, done = chain_step(s, a)
                new[s, a] = r + (0.0 if done else GAMMA * q[s2].max())
        if np.abs(new - q).max() < tol:
            return new
        q = new


def chain_config(**overrides) -> TabularQConfig:
    fields = {
        "n_actions": 2,
        "quantiser": StateQuantiser.discrete([N_STATES]),
        "gamma": GAMMA,
        "dtype": "float64",
    }
    return TabularQConfig(**(fields | overrides))


def q_table(learner: TabularQLearner) -> np.ndarray:
    return np.array([learner.q_values(np.array([s])) for s in range(GOAL)])


@pytest.mark.parametrize("table", ["dense", "sparse"])
def test_sweeping_every_pair_converges_to_value_iteration(table):
    learner = TabularQLearner(chain_config(table=table))
    for _ in range(400):
        for s in range(GOAL):
            for a in range(2):
                s2, r, done = chain_step(s, a)
                learner.observe(np.array([s]), a, r, np.array([s2]), done)
    np.testing.assert_allclose(q_table(learner), value_iteration()[:GOAL], atol=1e-3)


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_random_exploration_through_act_converges_too(dtype):
    learner = TabularQLearner(chain_config(dtype=dtype, seed=3))
    learner.epsilon = 1.0
    s = 0
    for _ in range(20_000):
        a = learner.act(np.array([s]))
        s2, r, done = chain_step(s, a)
        learner.observe(np.array([s]), a, r, np.array([s2]), done)
        s = 0 if done else s2
    np.testing.assert_allclose(q_table(learner), value_iteration()[:GOAL], atol=1e-3)
    learner.epsilon = 0.0
    assert [learner.act(np.array([s])) for s in range(GOAL)] == [1, 1, 1, 1]


def radio_config(**overrides) -> TabularQConfig:
    quantiser = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[31, 21])
    return TabularQConfig(**({"n_actions": 5, "quantiser": quantiser} | overrides))


def drive(learner: TabularQLearner, steps: int, seed: int = 0) -> list[int]:
    rng = np.random.default_rng(seed)
    obs = np.array([-70.0, 10.0])
    actions = []
    for _ in range(steps):
        a = learner.act(obs)
        nxt = obs + rng.normal(0, 3, 2)
        learner.observe(obs, a, float(nxt[1]) - a, nxt)
        actions.append(a)
        obs = nxt
    return actions


def test_sparse_and_dense_tables_agree():
    dense, sparse = TabularQLearner(radio_config()), TabularQLearner(radio_config(table="sparse"))
    assert drive(dense, 3000) == drive(sparse, 3000)
    grid = np.stack(np.meshgrid(np.linspace(-105, -35, 40), np.linspace(-12, 32, 30)), -1)
    for obs in grid.reshape(-1, 2):
        np.testing.assert_array_equal(dense.q_values(obs), sparse.q_values(obs))
    assert 0 < sparse.visited_states < dense.visited_states == 31 * 21
    assert sparse.memory_bytes() < dense.memory_bytes()


def test_same_seed_same_actions_and_tables():
    a, b = TabularQLearner(radio_config(seed=7)), TabularQLearner(radio_config(seed=7))
    assert drive(a, 2000) == drive(b, 2000)
    for obs in np.random.default_rng(0).uniform([-100, -10], [-40, 30], (300, 2)):
        np.testing.assert_array_equal(a.q_values(obs), b.q_values(obs))
    c = TabularQLearner(radio_config(seed=8))
    assert drive(c, 2000) != drive(TabularQLearner(radio_config(seed=7)), 2000)


def test_dense_memory_is_the_table_and_grows_with_bins():
    sizes = []
    for bins in (5, 10, 20):
        q = StateQuantiser(low=[0.0, 0.0], high=[1.0, 1.0], bins=[bins, bins])
        learner = TabularQLearner(TabularQConfig(n_actions=4, quantiser=q))
        assert learner.memory_breakdown() == {"q_table": bins * bins * 4 * 4}  # float32
        sizes.append(learner.memory_bytes())
    assert sizes[0] < sizes[1] < sizes[2] and sizes[2] == 4 * sizes[1]


def test_sparse_memory_grows_with_visits():
    learner = TabularQLearner(radio_config(table="sparse"))
    before = learner.memory_bytes()
    drive(learner, 3000)
    assert learner.memory_bytes() > before
    assert set(learner.memory_breakdown()) == {"q_table", "state_index"}


def test_ties_are_broken_at_random_and_epsilon_override_rules():
    learner = TabularQLearner(radio_config(epsilon=EpsilonSchedule.constant(1.0)))
    obs = np.array([-70.0, 10.0])
    assert len({learner.greedy(obs) for _ in range(50)}) > 1  # all-zero row: ties
    learner.observe(obs, 3, 5.0, obs)
    learner.epsilon = 0.0
    assert learner.current_epsilon == 0.0
    assert {learner.act(obs) for _ in range(20)} == {3}
    learner.epsilon = None
    assert learner.current_epsilon == 1.0
    assert learner.steps == 20


def test_learning_rate_is_alpha_and_tunable():
    learner = TabularQLearner(chain_config())
    assert learner.learning_rate == 0.5
    learner.learning_rate = 0.25
    td = learner.observe(np.array([3]), 1, 10.0, np.array([4]), done=True)
    assert td == 10.0
    assert learner.q_values(np.array([3]))[1] == pytest.approx(2.5)


def test_out_of_range_action_is_an_error():
    learner = TabularQLearner(chain_config())
    with pytest.raises(ValueError):
        learner.observe(np.array([0]), 2, 0.0, np.array([1]))
    with pytest.raises(ValueError):
        learner.observe(np.array([0]), -1, 0.0, np.array([1]))


@pytest.mark.parametrize("table", ["dense", "sparse"])
def test_save_load_round_trip_resumes_exactly(tmp_path, table):
    learner = TabularQLearner(radio_config(table=table, seed=5))
    drive(learner, 1500)
    learner.learning_rate, learner.epsilon = 0.3, 0.2
    path = tmp_path / "q.npz"
    learner.save(path)
    loaded = TabularQLearner.load(path)
    assert loaded.config == learner.config
    assert (loaded.steps, loaded.learning_rate, loaded.epsilon) == (1500, 0.3, 0.2)
    for obs in np.random.default_rng(1).uniform([-100, -10], [-40, 30], (200, 2)):
        np.testing.assert_array_equal(loaded.q_values(obs), learner.q_values(obs))
    assert loaded.memory_breakdown()["q_table"] <= learner.memory_breakdown()["q_table"]
    assert drive(loaded, 500, seed=9) == drive(learner, 500, seed=9)
    np.testing.assert_array_equal(
        loaded.q_values(np.array([-60.0, 5.0])), learner.q_values(np.array([-60.0, 5.0]))
    )


def test_a_table_over_the_state_sequence_keys_rows_by_history():
    learner = TabularQLearner(radio_config(table="sparse", window=2))
    a, b = np.array([-70.0, 10.0]), np.array([-60.0, 0.0])
    learner.act(a)
    learner.observe(a, 1, 1.0, b)  # state (-, -, -, -, s(a)) gets a row
    learner.act(b)
    learner.observe(b, 2, 2.0, a)  # state (-, -, s(a), 1, s(b))
    learner.act(a)
    learner.observe(a, 1, 3.0, b)  # (s(a), 1, s(b), 2, s(a)): the same a, another state
    assert learner.visited_states == 3
    learner.begin_episode()
    assert learner.q_values(a)[1] == pytest.approx(0.5 * 1.0)  # the episode's first state again
    with pytest.raises(ValueError, match="needs table = 'sparse'"):
        radio_config(window=2)
    assert radio_config(table="sparse", window=11).n_states > 10**40


def test_a_sequence_table_checkpoint_resumes_exactly(tmp_path):
    learner = TabularQLearner(radio_config(table="sparse", window=3, seed=4))
    drive(learner, 300)
    learner.save(tmp_path / "seq.npz")
    loaded = TabularQLearner.load(tmp_path / "seq.npz")
    assert loaded.visited_states == learner.visited_states > 100
    assert drive(loaded, 200, seed=9) == drive(learner, 200, seed=9)
    assert loaded.memory_breakdown()["q_table"] <= learner.memory_breakdown()["q_table"]
