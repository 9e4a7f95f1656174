#!/usr/bin/python3
"""PyTorch reference for the MAPG update that bench/update_bench measures (thesis Algorithm 1, Eq. 4.2).

The same networks and the same update, written the way a careful PyTorch user would: plain nn.Linear
layers, torch.optim.Adam, a preallocated tensor replay sampled with torch.randint + index_select inside the
timed loop, float32, one thread. `--grid` runs update_bench's grid and prints one row per case;
`--check` asserts the update does what the thesis says before anyone trusts its timings.
"""

import argparse
import copy
import ctypes
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

GAMMA = 0.99
TAU = 0.001
ACTOR_LR = 1e-4
CRITIC_LR = 1e-3
REPLAY_SIZE = 10_000  # transitions in the replay, as in update_bench

GRID_SHAPES = [(3, 1), (11, 3), (17, 6), (29, 3), (376, 17)]
GRID_HEADS = [1, 5, 10, 20, 50]
GRID_BATCHES = [64, 256]
# Hidden widths (first, second) of actor and critic alike, as update_bench's --widths: the thesis's 64-64, the
# 256-256 of SAC and today's TD3, the TD3 paper's 400-300.
KNOWN_WIDTHS = {"64": (64, 64), "64-64": (64, 64), "256": (256, 256), "256-256": (256, 256), "400-300": (400, 300)}


class Actor(nn.Module):
    """obs -> h1 (ReLU) -> h2 (ReLU) -> M*act (tanh); the bounds are [-1, 1], so the scaling is the identity."""

    def __init__(self, obs, act, heads, widths=(64, 64)):
        super().__init__()
        self.act, self.heads = act, heads
        self.l1 = nn.Linear(obs, widths[0])
        self.l2 = nn.Linear(widths[0], widths[1])
        self.l3 = nn.Linear(widths[1], heads * act)

    def forward(self, s):
        """(B, obs) -> (B, M, act): head m's action is output columns [m*act, (m+1)*act)."""
        h = F.relu(self.l2(F.relu(self.l1(s))))
        return torch.tanh(self.l3(h)).view(s.shape[0], self.heads, self.act)


class Critic(nn.Module):
    """h1 = relu(W1 s + b1); h2 = relu(W2h h1 + W2a a + b2); q = W3 h2 + b3 (the action joins after the
    first layer, thesis 5.2.1). W2 is kept as two Linear layers so the h1 part can be shared across heads."""

    def __init__(self, obs, act, widths=(64, 64)):
        super().__init__()
        self.l1 = nn.Linear(obs, widths[0])
        self.l2h = nn.Linear(widths[0], widths[1])
        self.l2a = nn.Linear(act, widths[1], bias=False)
        self.l3 = nn.Linear(widths[1], 1)

    def forward(self, s, a):
        """(B, obs), (B, act) -> (B,)."""
        h1 = F.relu(self.l1(s))
        return self.l3(F.relu(self.l2h(h1) + self.l2a(a))).squeeze(-1)

    def forward_heads(self, s, a):
        """(B, obs), (B, M, act) -> (B, M): Q(s, a_m) for every head, with W1 s and W2h h1 computed once."""
        h1 = F.relu(self.l1(s))
        base = self.l2h(h1).unsqueeze(1)
        return self.l3(F.relu(base + self.l2a(a))).squeeze(-1)


class Agent:
    """Online and target actor and critic, their Adam optimisers, and the update of Algorithm 1."""

    def __init__(self, obs, act, heads, foreach, widths=(64, 64)):
        self.act = act
        self.actor = Actor(obs, act, heads, widths)
        self.critic = Critic(obs, act, widths)
        self.target_actor = copy.deepcopy(self.actor)
        self.target_critic = copy.deepcopy(self.critic)
        for p in list(self.target_actor.parameters()) + list(self.target_critic.parameters()):
            p.requires_grad_(False)
        self.actor_params = list(self.actor.parameters())
        self.critic_params = list(self.critic.parameters())
        self.online_params = self.actor_params + self.critic_params
        self.target_params = list(self.target_actor.parameters()) + list(self.target_critic.parameters())
        self.actor_opt = torch.optim.Adam(self.actor_params, lr=ACTOR_LR, betas=(0.9, 0.999), eps=1e-8,
                                          foreach=foreach)
        self.critic_opt = torch.optim.Adam(self.critic_params, lr=CRITIC_LR, betas=(0.9, 0.999), eps=1e-8,
                                           foreach=foreach)

    @torch.no_grad()
    def target(self, r, s2, c):
        """Eq. 4.2: y = r + gamma * c * (1/M) sum_m Q'(s', rho'_m(s'))."""
        q_next = self.target_critic.forward_heads(s2, self.target_actor(s2)).mean(dim=1)
        return r + GAMMA * c * q_next

    def critic_loss(self, s, a, y):
        return F.mse_loss(self.critic(s, a), y)

    def critic_step(self, s, a, y):
        loss = self.critic_loss(s, a, y)
        self.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_opt.step()
        return loss.detach()

    def actor_backward(self, s, j):
        """-mean Q(s, rho_j(s)) through the updated critic; gradients land on the actor only. Only head j's
        slice of the output receives gradient because only it enters the loss (the gather)."""
        heads = self.actor(s)
        a_j = heads.gather(1, j.view(-1, 1, 1).expand(-1, 1, self.act)).squeeze(1)
        loss = -self.critic(s, a_j).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        loss.backward(inputs=self.actor_params)  # the critic's parameter gradients are neither computed nor applied
        return loss.detach()

    @torch.no_grad()
    def soft_update(self):
        """theta' <- (1 - tau) theta' + tau theta on both targets, one pass over each parameter list."""
        torch._foreach_mul_(self.target_params, 1.0 - TAU)
        torch._foreach_add_(self.target_params, self.online_params, alpha=TAU)

    def update(self, s, a, j, r, s2, c):
        y = self.target(r, s2, c)
        critic_loss = self.critic_step(s, a, y)
        actor_loss = self.actor_backward(s, j)
        self.actor_opt.step()
        self.soft_update()
        return critic_loss, actor_loss


class Replay:
    """A preallocated tensor replay: one packed float row per transition [s, a, r, s', c] and the head j."""

    def __init__(self, obs, act, heads, size, generator):
        self.obs, self.act, self.size, self.generator = obs, act, size, generator
        width = 2 * obs + act + 2
        self.rows = torch.empty(size, width)
        self.rows[:, :obs].normal_(generator=generator)                      # s
        self.rows[:, obs:obs + act].uniform_(-1.0, 1.0, generator=generator)  # a
        self.rows[:, obs + act].normal_(generator=generator)                 # r
        self.rows[:, obs + act + 1:2 * obs + act + 1].normal_(generator=generator)  # s'
        self.rows[:, -1] = (torch.rand(size, generator=generator) >= 0.01).float()  # c = 1 - terminated
        self.heads = torch.randint(heads, (size,), generator=generator)

    def sample(self, batch):
        idx = torch.randint(self.size, (batch,), generator=self.generator)
        rows = self.rows.index_select(0, idx)
        o, a = self.obs, self.act
        return (rows[:, :o], rows[:, o:o + a], self.heads.index_select(0, idx), rows[:, o + a],
                rows[:, o + a + 1:2 * o + a + 1], rows[:, -1])


def time_case(obs, act, heads, batch, seconds, repeats, warmup_seconds, foreach, widths=(64, 64), seed=0):
    """(updates per second, share of wall time on a CPU) of the best of `repeats` timed windows, and the rate
    of the fastest single update by this thread's CPU clock: the machine may be shared, and an interrupted
    window is only ever slower; a CPU share below 1 means another process took turns on the core, and then the
    least CPU time of an update is the speed of the code, as in update_bench. Replay sampling is timed too."""
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    agent = Agent(obs, act, heads, foreach, widths)
    replay = Replay(obs, act, heads, REPLAY_SIZE, generator)

    def window(window_seconds):
        count = 0
        shortest = float("inf")
        cpu_start = time.process_time()
        start = time.perf_counter()
        last = time.thread_time()
        while True:
            agent.update(*replay.sample(batch))
            count += 1
            now = time.thread_time()
            shortest = min(shortest, now - last)
            last = now
            elapsed = time.perf_counter() - start
            if elapsed >= window_seconds and count >= 3:
                return count / elapsed, (time.process_time() - cpu_start) / elapsed, 1.0 / shortest

    window(warmup_seconds)
    windows = [window(seconds) for _ in range(repeats)]
    rate, cpu_share, _ = max(windows)
    return rate, cpu_share, max(w[2] for w in windows)


def torch_sgemm_gflops(n=512, reps=3):
    """Best-of-reps rate of one float n x n matmul in this torch build (its BLAS), for context."""
    x, y = torch.randn(n, n), torch.randn(n, n)
    out = torch.empty(n, n)
    torch.mm(x, y, out=out)
    best = float("inf")
    for _ in range(reps):
        start = time.perf_counter()
        torch.mm(x, y, out=out)
        best = min(best, time.perf_counter() - start)
    return 2.0 * n ** 3 / best / 1e9


def keep_freed_memory():
    """Tells glibc's malloc to keep freed blocks up to 32 MiB in the heap instead of returning them to the
    system. Without it every (B, M, 64) temporary of the mean-over-heads target above glibc's mmap threshold
    is a fresh mapping whose pages fault in on each use, which made large-M cases about 10x slower here;
    an allocation-free C++ update has no such cost, so the reference should not pay it either."""
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return "default (no glibc)"
    m_trim_threshold, m_mmap_threshold = -1, -3  # <malloc.h>
    ok = libc.mallopt(m_mmap_threshold, 32 << 20) == 1 and libc.mallopt(m_trim_threshold, 256 << 20) == 1
    return "glibc mmap threshold 32 MiB, trim threshold 256 MiB" if ok else "default (mallopt refused)"


def loaded_blas():
    """The BLAS shared object this process mapped (torch's matmul speed depends on which one it is)."""
    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "blas" in line.rsplit("/", 1)[-1]}
    except OSError:
        return "unknown"
    return ", ".join(sorted(paths)) or "none found"


def check(foreach):
    """Asserts the reference implements the update it claims to; exits non-zero on the first failure."""
    torch.manual_seed(1)
    generator = torch.Generator().manual_seed(1)
    obs, act, heads, batch = 11, 3, 5, 64
    agent = Agent(obs, act, heads, foreach)
    replay = Replay(obs, act, heads, 1000, generator)
    s, a, j, r, s2, c = replay.sample(batch)

    # Eq. 4.2 against an explicit loop over heads.
    with torch.no_grad():
        proposals = agent.target_actor(s2)
        q_loop = torch.stack([agent.target_critic(s2, proposals[:, m]) for m in range(heads)], dim=1)
        y_loop = r + GAMMA * c * q_loop.mean(dim=1)
    y = agent.target(r, s2, c)
    assert torch.allclose(y, y_loop, rtol=1e-5, atol=1e-6), "Eq. 4.2 target differs from the per-head loop"

    # Head mask: with every sample on head 2, the other heads' rows of the last actor layer get exactly zero.
    j_fixed = torch.full_like(j, 2)
    agent.actor_backward(s, j_fixed)
    w_grad = agent.actor.l3.weight.grad.view(heads, act, -1)
    b_grad = agent.actor.l3.bias.grad.view(heads, act)
    for m in range(heads):
        nonzero = bool(w_grad[m].abs().sum() > 0 or b_grad[m].abs().sum() > 0)
        assert nonzero == (m == 2), f"head {m}: gradient {'present' if nonzero else 'missing'}"
    assert agent.actor.l1.weight.grad.abs().sum() > 0, "shared actor layer got no gradient"
    assert all(p.grad is None for p in agent.critic_params), "actor loss left gradients on the critic"

    # The actor step leaves the critic alone; the soft update is (1 - tau) theta' + tau theta.
    critic_before = [p.detach().clone() for p in agent.critic_params]
    agent.actor_opt.step()
    assert all(torch.equal(p, q) for p, q in zip(agent.critic_params, critic_before)), "actor step moved the critic"
    targets_before = [p.clone() for p in agent.target_params]
    agent.soft_update()
    for t, t0, p in zip(agent.target_params, targets_before, agent.online_params):
        assert torch.allclose(t, (1 - TAU) * t0 + TAU * p, rtol=1e-6, atol=1e-7), "soft update is wrong"

    # Repeated full updates on one fixed batch: finite losses, and the critic loss falls.
    critic_losses = []
    for _ in range(300):
        critic_loss, actor_loss = agent.update(s, a, j, r, s2, c)
        assert torch.isfinite(critic_loss) and torch.isfinite(actor_loss), "non-finite loss"
        critic_losses.append(float(critic_loss))
    first, last = critic_losses[0], sum(critic_losses[-10:]) / 10
    print(f"check: critic loss on a fixed batch {first:.4g} -> {last:.4g} (mean of the last 10) after 300 updates")
    assert last < 0.5 * first, f"critic loss did not halve on a fixed batch ({first} -> {last})"
    print("check: Eq. 4.2 target, head mask, critic untouched by the actor step, soft update: ok")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obs", type=int, default=17)
    parser.add_argument("--act", type=int, default=6)
    parser.add_argument("--heads", type=int, default=10, help="M, the number of action heads (1 = DDPG)")
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--seconds", type=float, default=1.0, help="seconds per timed window (default 1)")
    parser.add_argument("--repeats", type=int, default=3, help="timed windows per case; the best is reported")
    parser.add_argument("--warmup", type=float, default=0.2, help="untimed warm-up seconds per case")
    parser.add_argument("--widths", default="64",
                        help="hidden widths of actor and critic, comma-separated from 64, 256, 400-300 (default 64)")
    parser.add_argument("--grid", action="store_true", help="run update_bench's grid of cases")
    parser.add_argument("--check", action="store_true", help="assert the update is correct, then exit")
    parser.add_argument("--default-malloc", action="store_true",
                        help="leave glibc's malloc thresholds alone (see keep_freed_memory)")
    parser.add_argument("--foreach", action="store_true",
                        help="Adam(foreach=True); measured no faster than the default here, so off by default")
    args = parser.parse_args()
    if min(args.obs, args.act, args.heads, args.batch) < 1:
        parser.error("--obs, --act, --heads and --batch must be positive")
    if args.repeats < 1 or not args.seconds >= 0 or not args.warmup >= 0:
        parser.error("--repeats must be at least 1 and --seconds, --warmup non-negative")
    unknown = [w for w in args.widths.split(",") if w not in KNOWN_WIDTHS]
    if unknown:
        parser.error(f"--widths: expected 64, 256 or 400-300, got {', '.join(unknown)}")
    widths_list = [KNOWN_WIDTHS[w] for w in args.widths.split(",")]

    torch.set_num_threads(1)
    malloc = "default" if args.default_malloc else keep_freed_memory()
    foreach = True if args.foreach else None  # None: torch.optim.Adam's own default
    if args.check:
        check(foreach)
        return 0

    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}, Adam foreach={foreach}, float32, "
          f"best of {args.repeats} windows of {args.seconds:.2f} s per case")
    print(f"BLAS loaded: {loaded_blas()}")
    print(f"malloc: {malloc}")
    print(f"torch float matmul 512x512: {torch_sgemm_gflops():.1f} GFLOP/s (this build's BLAS, context only)")
    if args.grid:
        cases = [(w, o, a, m, b) for w in widths_list for (o, a) in GRID_SHAPES for b in GRID_BATCHES for m in GRID_HEADS]
    else:
        cases = [(w, args.obs, args.act, args.heads, args.batch) for w in widths_list]
    print(f"{'widths':>7} {'obs':>4} {'act':>4} {'M':>3} {'batch':>5} {'updates_per_s':>14} {'ms_per_update':>14} "
          f"{'cpu%':>5} {'fastest_ms':>11}")
    for widths, obs, act, heads, batch in cases:
        rate, cpu_share, fastest = time_case(obs, act, heads, batch, args.seconds, args.repeats, args.warmup,
                                             foreach, widths)
        name = f"{widths[0]}-{widths[1]}"
        print(f"{name:>7} {obs:4d} {act:4d} {heads:3d} {batch:5d} {rate:14.1f} {1e3 / rate:14.4f} "
              f"{100 * cpu_share:5.0f} {1e3 / fastest:11.4f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
