% Affordances (reasoner/kinds.py, reasoner/axioms/affordances.py): an argument of an action that
% needs a kind takes only objects of that kind, so ill-kinded actions are never grounded.
%   needs(N,I,K)   argument I (1-based) of action N must be of kind K      (the planner's facts)
%   is_a(O,K)      object O is of kind K, closed upward (an object of unknown kind: every kind)
% An action schema with kinded arguments grounds act/1 only where fits(N,I,X) holds for each
% of them (ActionSchema.asp(kinded=...)).

#program base.
fits(N,I,O) :- needs(N,I,_), object(O), is_a(O,K) : needs(N,I,K).
