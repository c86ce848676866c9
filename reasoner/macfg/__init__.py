"""The syntax of action: the MACFG on-line parser, the probabilistic Viterbi parser, trees,
the tree bank and reverse parsing to robot commands (SPEC §2, §3).

>>> from reasoner.macfg import OnlineParser
>>> from reasoner.observations import Triplet
>>> parser = OnlineParser()
>>> print(parser.feed(Triplet(subject="LeftHand", action="Grasp", patient="Knife")))
(HP (H LeftHand) (AP (A Grasp1) (O Knife)))
"""
from .actions import ActionTable, action_name, default_action_table, load_action_table, parse_action_table
from .commands import (action_labels, commands_from_forests, commands_from_triplets, forests_from_commands,
                       reverse_parse, triplets_from_commands)
from .generate import Vocabulary, default_vocabulary, iter_episode, random_visual_sentence, simulate_episode
from .grammar import MACFG, PMACFG, Grammar, Rule, Symbol, load_grammar, parse_grammar
from .online import MACFGWarning, OnlineParser, Step, parse_triplets
from .tree import DUMMY, Forest, Tree, parse_forest, parse_tree
from .treebank import (Treebank, TreebankEntry, TreebankEpisode, episode_from_parser, episode_name,
                       format_treebank, parse_treebank, read_treebank, write_treebank)
from .viterbi import (Parse, Position, ViterbiParser, kbest_parse, nltk_equivalent, sentence_positions,
                      viterbi_parse)
from ..errors import GrammarError, MACFGError

__all__ = [
    "ActionTable", "action_name", "default_action_table", "load_action_table", "parse_action_table",
    "action_labels", "commands_from_forests", "commands_from_triplets", "forests_from_commands", "reverse_parse",
    "triplets_from_commands",
    "Vocabulary", "default_vocabulary", "iter_episode", "random_visual_sentence", "simulate_episode",
    "MACFG", "PMACFG", "Grammar", "Rule", "Symbol", "load_grammar", "parse_grammar",
    "MACFGWarning", "OnlineParser", "Step", "parse_triplets",
    "DUMMY", "Forest", "Tree", "parse_forest", "parse_tree",
    "Treebank", "TreebankEntry", "TreebankEpisode", "episode_from_parser", "episode_name", "format_treebank",
    "parse_treebank",
    "read_treebank", "write_treebank",
    "Parse", "Position", "ViterbiParser", "kbest_parse", "nltk_equivalent", "sentence_positions", "viterbi_parse",
    "GrammarError", "MACFGError",
]
