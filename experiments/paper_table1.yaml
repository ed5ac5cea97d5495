# The paper's Table 1 (Yang et al., CoRL 2018: graph recall on CLEVR, R@K in percent, AUC
# in [0, 1]), keyed by the labels curio's experiments give the same policies. report.html
# prints each row under curio's (outputs.reference in table1.yaml and ablation_wo_v.yaml).
source: "the paper's Table 1 (Yang et al., CoRL 2018)"
label: paper
# What the paper measured with (its section 5: 12 folds of 50 images per test set, and R@K up
# to 50 rounds): report.html shows these rows only beside a run with the same protocol.
protocol: {folds: 12, images_per_fold: 50, rounds: 50}
rows:
  Random:
    standard: {R@10: 28.3, R@20: 36.5, R@50: 59.4, AUC: 0.41}
    novel:    {R@10: 23.4, R@20: 31.2, R@50: 54.0, AUC: 0.36}
    mixed:    {R@10: 27.0, R@20: 37.3, R@50: 63.2, AUC: 0.43}
  Entropy:
    standard: {R@10: 29.5, R@20: 39.1, R@50: 65.5, AUC: 0.44}
    novel:    {R@10: 28.3, R@20: 36.3, R@50: 61.9, AUC: 0.42}
    mixed:    {R@10: 29.9, R@20: 40.7, R@50: 70.7, AUC: 0.47}
  Entropy+Context:
    standard: {R@10: 38.0, R@20: 52.5, R@50: 67.1, AUC: 0.52}
    novel:    {R@10: 35.2, R@20: 46.5, R@50: 59.5, AUC: 0.46}
    mixed:    {R@10: 38.5, R@20: 49.9, R@50: 66.4, AUC: 0.52}
  Ours:
    standard: {R@10: 42.1, R@20: 59.1, R@50: 89.3, AUC: 0.63}
    novel:    {R@10: 43.3, R@20: 58.4, R@50: 88.9, AUC: 0.64}
    mixed:    {R@10: 42.9, R@20: 60.1, R@50: 90.3, AUC: 0.64}
  Ours w/o V:
    standard: {R@10: 25.8, R@20: 50.6, R@50: 84.1, AUC: 0.55}
    novel:    {R@10: 25.5, R@20: 50.0, R@50: 85.2, AUC: 0.55}
    mixed:    {R@10: 26.8, R@20: 51.7, R@50: 87.2, AUC: 0.57}
