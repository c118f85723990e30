(O (ame elo_redxo "Iÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ(B (name z(na)1) (=> ))
ÿÿs the box "Is the $B) )
