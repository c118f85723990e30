(Q (name x) (p a))
