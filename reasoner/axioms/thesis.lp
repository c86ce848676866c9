% The four common-sense axioms of the thesis [6.5.5] (SPEC §5), written in the lexicon's
% argument order: contained(Container, Content) -- hiding(bucket,ball) gives contained(bucket,ball).
% The thesis writes them with an existential; they are meant universally, as here.

#program base.
transitive_containment.   % A2 below makes containment transitive (read by commonsense.lp)

#program state(t).

% A1  contained(y,x) & on_top(z,y) -> on_top(z,x)
%     What sits on a container also sits on what the container holds.
derive("A1",on_top(Z,X),(contained(Y,X),on_top(Z,Y)),t) :-
    holds(contained(Y,X),t), holds(on_top(Z,Y),t).

% A2  contained(y,x) & contained(z,y) -> contained(z,x)
%     Containment is transitive: what the inner container holds, the outer one holds too.
derive("A2",contained(Z,X),(contained(Y,X),contained(Z,Y)),t) :-
    holds(contained(Y,X),t), holds(contained(Z,Y),t).

% A3  contained(y,x) & divided(y) -> divided(x)
%     Cutting a container (a stack, a sandwich) also divides what it holds.
derive("A3",divided(X),(contained(Y,X),divided(Y)),t) :-
    holds(contained(Y,X),t), holds(divided(Y),t).

% A4  contained(y,x) & on_top(y,z) -> on_top(x,z)
%     What a container holds is on top of whatever the container is on top of.
derive("A4",on_top(X,Z),(contained(Y,X),on_top(Y,Z)),t) :-
    holds(contained(Y,X),t), holds(on_top(Y,Z),t).
