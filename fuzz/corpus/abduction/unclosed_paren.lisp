(B (name r1) (=> (p x) (q x))
