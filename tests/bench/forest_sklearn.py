#!/usr/bin/python3
"""The forest stage's protocol in scikit-learn, for the side-by-side benchmark.

Reads the CSV written by `dustrim-forest --export FILE` (the data set, the
train/test split, the cross-validation folds and the class-balanced classifier
rows, plus the grid in header comments), runs the same grid search with the
same folds (PredefinedSplit) for the same five models, refits the best
setting on the training rows, and reports the test metrics, the CV mean and
spread of the chosen setting, and the wall time of the grid search and of
the refit.  With --ours FILE (dustrim-forest's metrics table) it also prints
both side by side and whether each test metric agrees within sklearn's
cross-validation spread.

Run it with Debian's interpreter: /usr/bin/python3 (python3-sklearn).
"""
import argparse
import math
import sys
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier, RandomForestRegressor
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, PredefinedSplit, cross_val_score

KG_TO_NG = 1e12
M_TO_UM = 1e6

# name, target column, rows, display scale, display unit (as in src/learn/learn.c)
MODELS = [
    ("gain_loss", "gain", "balanced", 1.0, "1"),
    ("dmass_gain", "dmass", "gain", KG_TO_NG, "ng"),
    ("dmass_loss", "dmass", "loss", KG_TO_NG, "ng"),
    ("dthickness", "dthickness", "all", M_TO_UM, "um"),
    ("dporosity", "dporosity", "all", 1.0, "1"),
]


# Agreement: within SPREAD standard deviations of sklearn's score over the
# cross-validation folds.
SPREAD = 2.0


def verdict(ok):
    return "agree" if ok else "DIFFER"


def read_export(path):
    meta = {}
    with open(path) as f:
        lines = f.read().splitlines()
    body = []
    for line in lines:
        if line.startswith("#"):
            if "=" in line:
                k, v = line[1:].split("=", 1)
                meta[k.strip()] = v.strip()
        else:
            body.append(line)
    header = body[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in body[1:]])
    return meta, header, data


def ints(text):
    return [int(v) for v in text.split(",")]


def read_ours(path):
    """Our metrics table: 'model metric value units' lines of the first block."""
    out = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                if out and not line.strip():
                    break
                continue
            model, metric, value, _unit = line.split()
            out[(model, metric)] = float(value)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--ours", help="dustrim-forest metrics table to compare with")
    ap.add_argument("--jobs", type=int, default=1, help="n_jobs of each forest (threads)")
    ap.add_argument("--seeds", type=int, default=5,
                    help="random_state values for sklearn's spread at our setting (with --ours)")
    args = ap.parse_args()

    meta, header, a = read_export(args.csv)
    col = {name: i for i, name in enumerate(header)}
    feats = header[1:header.index("dmass")]
    X = a[:, [col[f] for f in feats]].copy()
    # scikit-learn ignores split points closer than FEATURE_THRESHOLD = 1e-7
    # (absolute, in feature units) and treats such a node as constant in that
    # feature, so SI features of size 1e-16..1e-5 (ke in J, masses in kg,
    # lengths in m) are nearly unusable to it as they stand.  Trees only see
    # the order of a feature's values, so we hand it log10 of those columns:
    # the same orderings, hence the same candidate partitions.
    tiny = [j for j in range(X.shape[1]) if X[:, j].min() > 0 and X[:, j].max() < 1e-3]
    X[:, tiny] = np.log10(X[:, tiny])
    dmass = a[:, col["dmass"]]
    target = {"gain": (dmass > 0).astype(int), "dmass": dmass,
              "dthickness": a[:, col["dthickness"]], "dporosity": a[:, col["dporosity"]]}
    is_test = a[:, col["is_test"]] == 1
    fold = a[:, col["fold"]].astype(int)
    balanced = a[:, col["balanced"]] == 1
    seed = int(meta["seed"])
    boot = meta["bootstrap"] == "1"
    grid = {
        "n_estimators": ints(meta["grid.n_trees"]),
        "max_depth": [None if d == 0 else d for d in ints(meta["grid.max_depth"])],
        "min_samples_leaf": ints(meta["grid.min_leaf"]),
        "max_features": [None if m == 0 else m for m in ints(meta["grid.max_features"])],
    }
    ours = read_ours(args.ours) if args.ours else None

    print(f"sklearn: {len(a)} rows, {len(feats)} features, {int((~is_test).sum())} train, "
          f"{int(is_test.sum())} test, grid {grid}, forest n_jobs {args.jobs}")
    print("log10 taken of: " + ",".join(feats[j] for j in tiny))
    total = 0.0
    agree_all = True
    for name, tgt, rows, scale, unit in MODELS:
        rows_sel = {"balanced": balanced, "gain": dmass > 0, "loss": dmass <= 0,
                    "all": np.ones(len(a), bool)}[rows]
        tr = ~is_test & rows_sel
        te = is_test & (rows_sel if rows != "balanced" else True)
        # Targets in display units (ng, um): scikit-learn treats a node whose
        # impurity is below DBL_EPSILON as pure, which with SI masses
        # (variance ~1e-22 kg^2) stops every tree at the root.  Trees are
        # equivariant under target scaling, so this changes nothing else.
        y = target[tgt] * (scale if name != "gain_loss" else 1)
        if name == "gain_loss":
            est = RandomForestClassifier(criterion=meta["criterion"], bootstrap=boot,
                                         random_state=seed, n_jobs=args.jobs)
            scoring = "accuracy"
        else:
            est = RandomForestRegressor(bootstrap=boot, random_state=seed, n_jobs=args.jobs)
            scoring = "neg_mean_squared_error"
        gs = GridSearchCV(est, grid, scoring=scoring, cv=PredefinedSplit(fold[tr]), refit=False)
        t0 = time.perf_counter()
        gs.fit(X[tr], y[tr])
        t1 = time.perf_counter()
        best = gs.best_index_
        est.set_params(**gs.cv_results_["params"][best])
        est.fit(X[tr], y[tr])
        t2 = time.perf_counter()
        total += t2 - t0
        pred = est.predict(X[te])
        cv_mean = gs.cv_results_["mean_test_score"][best]
        cv_sd = gs.cv_results_["std_test_score"][best]
        p = gs.cv_results_["params"][best]
        ptxt = (f"trees {p['n_estimators']} depth {p['max_depth'] or 0} "
                f"leaf {p['min_samples_leaf']} mtry {p['max_features'] or 0}")
        # sklearn's CV score at the setting our grid search chose
        at_ours = None
        if ours:
            want = {"n_estimators": int(ours[(name, "n_trees")]),
                    "max_depth": int(ours[(name, "max_depth")]) or None,
                    "min_samples_leaf": int(ours[(name, "min_leaf")]),
                    "max_features": int(ours[(name, "max_features")]) or None}
            k = gs.cv_results_["params"].index(want)
            # the spread from the forests' own randomness: the same setting
            # and folds under other random_state values
            scores = [gs.cv_results_["mean_test_score"][k]]
            for extra in range(1, args.seeds):
                est_k = clone(est).set_params(random_state=seed + extra, **want)
                scores.append(cross_val_score(est_k, X[tr], y[tr], scoring=scoring,
                                              cv=PredefinedSplit(fold[tr])).mean())
            seed_sd = float(np.std(scores)) if len(scores) > 1 else 0.0
            at_ours = (gs.cv_results_["mean_test_score"][k],
                       max(gs.cv_results_["std_test_score"][k], seed_sd), seed_sd)
        if name == "gain_loss":
            acc = float(np.mean(pred == y[te]))
            print(f"{name:11s} {ptxt}  accuracy {acc:.4f} (cv {cv_mean:.4f} +- {cv_sd:.4f})"
                  f"  [grid {t1 - t0:.2f} s, fit {t2 - t1:.2f} s]")
            if ours:
                o, ocv = ours[(name, "accuracy")], ours[(name, "cv_accuracy_mean")]
                sd = at_ours[1]
                ok_cv = abs(ocv - at_ours[0]) <= SPREAD * sd
                ok_test = abs(o - acc) <= SPREAD * max(cv_sd, at_ours[2])
                agree_all &= ok_cv and ok_test
                print(f"    ours: test accuracy {o:.4f} (diff {o - acc:+.4f}, {verdict(ok_test)});"
                      f" cv {ocv:.4f} vs sklearn {at_ours[0]:.4f} +- {sd:.4f} at our setting"
                      f" (sd: folds {gs.cv_results_['std_test_score'][k]:.4f}, seeds {at_ours[2]:.4f};"
                      f" {verdict(ok_cv)})")
        else:
            err = y[te] - pred
            mae = float(np.mean(np.abs(err)))
            mse = float(np.mean(err ** 2))
            rmse = math.sqrt(mse)
            sst = float(np.sum((y[te] - y[te].mean()) ** 2))
            r2 = 1 - float(np.sum(err ** 2)) / sst if sst > 0 else float("nan")
            print(f"{name:11s} {ptxt}  MAE {mae:.4g} RMSE {rmse:.4g} {unit} R2 {r2:.4f}"
                  f"  (cv RMSE {math.sqrt(-cv_mean):.4g} {unit})"
                  f"  [grid {t1 - t0:.2f} s, fit {t2 - t1:.2f} s]")
            if ours:
                o_mse = ours[(name, "rmse")] ** 2
                o_cv = ours[(name, "cv_rmse")] ** 2
                sd = at_ours[1]
                ok_cv = abs(o_cv + at_ours[0]) <= SPREAD * sd
                ok_test = abs(o_mse - mse) <= SPREAD * max(cv_sd, at_ours[2])
                agree_all &= ok_cv and ok_test
                print(f"    ours: MAE {ours[(name, 'mae')]:.4g} RMSE {ours[(name, 'rmse')]:.4g} {unit}"
                      f" R2 {ours[(name, 'r2')]:.4f} (test MSE diff {abs(o_mse - mse) / max(cv_sd, at_ours[2]):.2f}"
                      f" sd, {verdict(ok_test)}); cv RMSE {math.sqrt(o_cv):.4g} vs sklearn"
                      f" {math.sqrt(-at_ours[0]):.4g} at our setting"
                      f" ({abs(o_cv + at_ours[0]) / sd:.2f} sd, {verdict(ok_cv)})")
    print(f"sklearn total (grid searches + refits): {total:.2f} s")
    if ours:
        print(f"metrics agree within {SPREAD:g} sd of sklearn's cross-validation spread: "
              + ("yes" if agree_all else "NO"))
    return 0 if agree_all else 1


if __name__ == "__main__":
    sys.exit(main())
