#!/usr/bin/python3
"""One Baum-Welch step of a Gaussian HMM from given initial parameters, two ways:
with pomegranate, and written out directly in float64 numpy/scipy (log-space forward-backward).

Reads a JSON file {initial, transition, means, covariances, sequences} and writes
{log_likelihood_before, transition, means, covariances, log_likelihood_after, seconds,
 exact: {log_likelihood_before, transition, means, covariances}}.
Used by Hubot's tests as independent reference implementations.
"""
import json
import sys
import time

import numpy
from scipy.special import logsumexp
from scipy.stats import multivariate_normal
from pomegranate import HiddenMarkovModel, MultivariateGaussianDistribution


def build(p):
    dists = [MultivariateGaussianDistribution(numpy.array(m), numpy.array(c))
             for m, c in zip(p["means"], p["covariances"])]
    return HiddenMarkovModel.from_matrix(numpy.array(p["transition"]), dists,
                                         numpy.array(p["initial"]), merge="None")


def exact_em_step(p):
    pi = numpy.array(p["initial"])
    a = numpy.array(p["transition"])
    mus = [numpy.array(m) for m in p["means"]]
    covs = [numpy.array(c) for c in p["covariances"]]
    k = len(mus)
    with numpy.errstate(divide="ignore"):
        log_a, log_pi = numpy.log(a), numpy.log(pi)
    gammas, xis, xs, total = [], numpy.zeros((k, k)), [], 0.0
    for x in p["sequences"]:
        x = numpy.array(x)
        t_len = len(x)
        log_b = numpy.array([[multivariate_normal.logpdf(x[t], mus[j], covs[j]) for j in range(k)]
                             for t in range(t_len)])
        fwd, bwd = numpy.zeros((t_len, k)), numpy.zeros((t_len, k))
        fwd[0] = log_pi + log_b[0]
        for t in range(1, t_len):
            fwd[t] = logsumexp(fwd[t - 1][:, None] + log_a, axis=0) + log_b[t]
        for t in range(t_len - 2, -1, -1):
            bwd[t] = logsumexp(log_a + log_b[t + 1] + bwd[t + 1], axis=1)
        ll = logsumexp(fwd[-1])
        total += ll
        gammas.append(numpy.exp(fwd + bwd - ll))
        for t in range(t_len - 1):
            xis += numpy.exp(fwd[t][:, None] + log_a + log_b[t + 1] + bwd[t + 1] - ll)
        xs.append(x)
    x_all, g_all = numpy.vstack(xs), numpy.vstack(gammas)
    from_counts = sum(g[:-1].sum(0) for g in gammas)
    transition = xis / from_counts[:, None]
    means, covariances = [], []
    for j in range(k):
        w = g_all[:, j]
        mu = (w[:, None] * x_all).sum(0) / w.sum()
        c = ((x_all - mu).T * w) @ (x_all - mu) / w.sum()
        means.append(mu.tolist())
        covariances.append(c.tolist())
    return {"log_likelihood_before": total, "transition": transition.tolist(), "means": means,
            "covariances": covariances}


def main(inp, out):
    with open(inp) as f:
        p = json.load(f)
    seqs = [numpy.array(s) for s in p["sequences"]]
    model = build(p)
    before = sum(model.log_probability(s) for s in seqs)
    iterations = int(p.get("iterations", 1))
    # Each EM step is pomegranate's own E-step (summarize) and M-step (from_summaries), the
    # calls its fit() makes; fit() itself cannot run exactly N steps (it runs N + 1 for
    # max_iterations=N, and fails for 0).
    # Timed: the median over `repeat` runs of the steps, each run from the start model.
    times = []
    for _ in range(int(p.get("repeat", 1))):
        model = build(p)
        start = time.perf_counter()
        for _ in range(iterations):
            model.summarize(seqs, algorithm="baum-welch", check_input=True)
            model.from_summaries(use_pseudocount=False)
        times.append(time.perf_counter() - start)
    seconds = sorted(times)[len(times) // 2]
    after = sum(model.log_probability(s) for s in seqs)
    k = len(p["means"])
    dense = model.dense_transition_matrix()
    # States keep their order; pomegranate appends its start and end states.
    names = [s.name for s in model.states]
    order = [names.index(str(i)) if str(i) in names else i for i in range(k)]
    transition = [[dense[order[i]][order[j]] for j in range(k)] for i in range(k)]
    means, covs = [], []
    for i in range(k):
        mu, cov = model.states[order[i]].distribution.parameters
        means.append(list(map(float, mu)))
        covs.append([list(map(float, r)) for r in numpy.array(cov)])
    with open(out, "w") as f:
        json.dump({"log_likelihood_before": before, "log_likelihood_after": after,
                   "transition": transition, "means": means, "covariances": covs,
                   "seconds": seconds, "exact": exact_em_step(p)}, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
