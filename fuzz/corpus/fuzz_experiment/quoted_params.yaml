extends: table1.yaml
experiment: quoted_params
policies:
  - label: Py
    type: python
    params: {file: p.py, class: P, n: "12", b: 'true', t: '~', l: ["12", 12, 'a b', ~, {k: "no"}], m: {x: "1", y: [1, "2"]}}
