% Transitive closure benchmark for SWI-Prolog tabling (tools/bench/rules/run.sh).
% Usage: swipl -q tc.pl EDGES.pl   -- prints the number of path/2 answers.
:- initialization(main, main).
:- table path/2.

path(X, Y) :- edge(X, Y).
path(X, Z) :- path(X, Y), edge(Y, Z).

main :-
    current_prolog_flag(argv, [Edges|_]),
    load_files(Edges, []),
    aggregate_all(count, path(_, _), N),
    format("~d~n", [N]).
