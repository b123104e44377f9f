- [1, 2.5, ~, true, !!str x]
- {a: |
    lit
  , b: 1e-400}
