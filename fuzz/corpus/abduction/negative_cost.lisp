(O (name e) (^ (p A :-3)))
